// SPDX-License-Identifier: Apache-2.0
#pragma once
// A firmware context in one aligned allocation, set up with a scene's CT and views.
#include <cstddef>
#include <string>

#include "aligned_array.hpp"
#include "drr/drr.h"
#include "timing_scene.hpp"

namespace drr::timing {

// Throws std::runtime_error naming the call and the status when status is not DRR_OK.
void check(drr_status status, const std::string &call);

struct Context {
    AlignedArray<unsigned char> memory;  // exactly drr_context_size() bytes, rounded up to 64
    std::size_t bytes = 0;               // drr_context_size()
    drr_context *ctx = nullptr;
};

// A configuration of the scene's views and largest detector with `features` on `threads` threads
// (borrowed slabs, no mutual-information histogram).
drr_config scene_config(const TimingScene &scene, uint32_t features, int threads);

// Sizes, allocates and initialises a context for `config`, then sets the scene's CT and views.
void open_context(const drr_config &config, const TimingScene &scene, Context &out);

}  // namespace drr::timing
