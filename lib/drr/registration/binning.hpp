// SPDX-License-Identifier: Apache-2.0
#pragma once
// 2 x 2 binning for coarse-to-fine registration: an image's binned pixel is the mean of its four
// pixels (a trailing odd row or column is dropped), and the binned imager has pixels twice the
// pitch centred where those four pixels' centres average, so a DRR rendered with it samples the
// same detector area at a quarter of the rays.
#include <cstdint>

#include "drr/common/types.hpp"

namespace drr {

// The imager of `view` binned 2 x 2: cols / 2 x rows / 2 pixels (rounded down) of twice the
// pitch, the detector centre moved by half a pixel along an axis whose count was odd.
ViewDesc binned_imager(const ViewDesc &view);

// Bins a cols x rows image into (cols / 2) x (rows / 2) pixels at `out`. With a mask (nonzero:
// counts), a binned pixel counts only when its four pixels do; out_mask is then written too.
void bin_image(const float *image, const std::uint8_t *mask, int cols, int rows, float *out, std::uint8_t *out_mask);

}  // namespace drr
