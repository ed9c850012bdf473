// SPDX-License-Identifier: Apache-2.0
#pragma once
// drr-timing's light slabs: built in memory for the scene (small, as the detector is binned), or
// read from the files the host built (fopen/fread), each in one DRR_SLAB_ALIGNMENT aligned blob.
#include <cstdint>
#include <string>
#include <vector>

#include "aligned_array.hpp"
#include "drr/drr.h"
#include "timing_scene.hpp"

namespace drr::timing {

struct Slabs {
    int count = 0;
    AlignedArray<unsigned char> blob[max_views];  // header, then payload
    drr_slab_info info[max_views]{};
    std::string description;  // where they came from

    std::uint64_t bytes() const;
};

// Builds the slab of each of the scene's views (uint16, the scene's focal_mm / image_mm) with the
// library's exact ray casting, on a context of its own (Siddon and light field, `threads`
// threads) that is freed when done, as is the float buffer of the samples.
void build_slabs(const TimingScene &scene, int threads, Slabs &out);

// Reads the slab files, one per view; the header is checked here, the rest by drr_attach_slab().
void read_slabs(const std::vector<std::string> &paths, Slabs &out);

// The scene's views and search space from the slabs' headers (the search: the part all cover).
void set_slab_views(const Slabs &slabs, TimingScene &scene);

// Attaches slab k to view k (borrowed: keep `slabs` alive while the context renders).
void attach_slabs(drr_context *ctx, const Slabs &slabs);

}  // namespace drr::timing
