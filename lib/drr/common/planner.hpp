// SPDX-License-Identifier: Apache-2.0
#pragma once
// The one place that decides how much memory a configuration needs and where each part lives.
// drr_context_size() and drr_context_init() both ask it, so size and layout never disagree.
#include <cstddef>

#include "drr/common/status.hpp"
#include "drr/common/types.hpp"

namespace drr {

// Byte offsets from the start of the context memory, each a multiple of context_alignment.
struct Layout {
    std::size_t views = 0;  // max_views ViewDesc
    std::size_t outputs = 0;  // max_views ViewOutput
    std::size_t slabs = 0;  // light field: max_views SlabSlot (0 without)
    std::size_t slab_buffers = 0;        // light field with loaded slabs: max_views buffers
    std::size_t slab_buffer_stride = 0;  // bytes from one view's buffer to the next
    std::size_t drr_images = 0;  // registration: max_views DRRs of max_cols x max_rows floats
    std::size_t coarse_radiographs = 0;    // registration: per view coarse_pixels(max_cols, max_rows) floats
    std::size_t coarse_masks = 0;          // registration: per view coarse_pixels(max_cols, max_rows) bytes
    std::size_t radiograph_gradients = 0;  // registration: per view 2 x (max_cols x max_rows + coarse) floats
    std::size_t band_sums = 0;   // registration: the similarity measures' band sums
    std::size_t histograms = 0;  // registration with mutual information: threads x bins x bins counts
    std::size_t calibration_table = 0;  // with calibration: mu of every int16 HU (calibration.hpp)
    std::size_t total = 0;       // bytes of the whole context
};

Status check_config(const Config &config);

// Lays out a valid configuration; writes *out only on success.
Status plan_layout(const Config &config, Layout *out);

}  // namespace drr
