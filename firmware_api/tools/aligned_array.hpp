// SPDX-License-Identifier: Apache-2.0
#pragma once
// One 64-byte aligned allocation of `count` values, made before anything is timed and freed at the
// end: drr-timing's context, slabs, images and latency arrays. Values are not initialised.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>

#include "drr/drr.h"

namespace drr::timing {

template <typename T>
class AlignedArray {
public:
    AlignedArray() = default;
    explicit AlignedArray(std::size_t count) : count_(count) {
        if (count == 0) return;
        if (count > (SIZE_MAX - DRR_CONTEXT_ALIGNMENT) / sizeof(T)) throw std::bad_alloc();
        const std::size_t bytes =
            (count * sizeof(T) + DRR_CONTEXT_ALIGNMENT - 1) / DRR_CONTEXT_ALIGNMENT * DRR_CONTEXT_ALIGNMENT;
        memory_.reset(static_cast<T *>(std::aligned_alloc(DRR_CONTEXT_ALIGNMENT, bytes)));
        if (!memory_) throw std::bad_alloc();
    }

    T *data() { return memory_.get(); }
    const T *data() const { return memory_.get(); }
    std::size_t size() const { return count_; }
    T &operator[](std::size_t i) { return memory_.get()[i]; }
    const T &operator[](std::size_t i) const { return memory_.get()[i]; }

private:
    struct Free {
        void operator()(T *p) const { std::free(p); }
    };
    std::unique_ptr<T, Free> memory_;
    std::size_t count_ = 0;
};

}  // namespace drr::timing
