// SPDX-License-Identifier: Apache-2.0
#pragma once
// What the fuzz targets share: a check that aborts (libFuzzer and the replay driver report it as
// a crash), a reader of fixed-size values from the input, and a context in aligned memory.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "../config_support.hpp"
#include "drr/drr.h"

namespace drr::fuzz {

// A broken promise of the library: print it and abort.
inline void expect(bool ok, const char *what) {
    if (ok) return;
    std::fprintf(stderr, "fuzz: %s\n", what);
    std::abort();
}

// How many calls of each kind were accepted ("render siddon raw", "slab attach", ...), counted by
// the targets: the replay driver prints them, and fails with --expect-accepted when one is zero,
// so a corpus that no longer reaches the checks on accepted calls does not pass unnoticed.
inline std::map<std::string, std::size_t> &accepted_counts() {
    static std::map<std::string, std::size_t> counts;
    return counts;
}
inline void count_accepted(const std::string &kind) { ++accepted_counts()[kind]; }

// Takes values from the input front to back; past its end every value is zero bytes.
class Input {
public:
    Input(const uint8_t *data, std::size_t size) : data_(data), size_(size) {}
    template <typename T>
    T take() {
        T value;
        std::memset(&value, 0, sizeof value);
        const std::size_t n = at_ < size_ ? (size_ - at_ < sizeof value ? size_ - at_ : sizeof value) : 0;
        if (n > 0) std::memcpy(&value, data_ + at_, n);
        at_ += n;
        return value;
    }
    const uint8_t *rest() const { return data_ + (at_ < size_ ? at_ : size_); }
    std::size_t rest_size() const { return at_ < size_ ? size_ - at_ : 0; }

private:
    const uint8_t *data_;
    std::size_t size_;
    std::size_t at_ = 0;
};

// The first `alignment`-aligned byte of storage that has `alignment` spare bytes at its end.
inline unsigned char *aligned_start(std::vector<unsigned char> &storage, std::size_t alignment) {
    const std::uintptr_t p = reinterpret_cast<std::uintptr_t>(storage.data());
    return storage.data() + (alignment - p % alignment) % alignment;
}

// Context memory of DRR_CONTEXT_ALIGNMENT, kept for the process (fuzz targets reuse it).
struct ContextMemory {
    std::vector<unsigned char> storage;
    unsigned char *bytes = nullptr;
    std::size_t size = 0;
    drr_context *ctx = nullptr;

    // False when the configuration is refused.
    bool init(const drr_config &cfg) {
        size = drr_context_size(&cfg);
        if (size == 0) return false;
        storage.assign(size + DRR_CONTEXT_ALIGNMENT, 0);
        bytes = aligned_start(storage, DRR_CONTEXT_ALIGNMENT);
        return drr_context_init(bytes, size, &cfg, &ctx) == DRR_OK;
    }
    std::vector<unsigned char> snapshot() const { return std::vector<unsigned char>(bytes, bytes + size); }
    bool same_as(const std::vector<unsigned char> &before) const {
        return before.size() == size && std::memcmp(before.data(), bytes, size) == 0;
    }
};

}  // namespace drr::fuzz
