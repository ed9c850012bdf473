// SPDX-License-Identifier: Apache-2.0
#pragma once
// Least-squares fitted slab slices (issue 18): instead of point samples of the line integral, each
// slice's samples are the coefficients of the bilinear hats (the kernel's own (s, t) basis) that
// fit a supersampled slice best in least squares. The kernel, its reads and the format stay as
// they are; only the values change (the interpolated images are closer to Siddon's at the kinks
// and steps that point samples cut).
#include <vector>

#include "drr/drr.h"

namespace drr::tools {

// The plan of the fine slice that fits `info`'s slices: the same planes, s and t at step / r from
// one sample spacing before the first sample to one after the last (fine index r * (k + 1) is
// sample k); the fit reads the part from the first sample to the last.
drr_slab_info fine_slice_info(const drr_slab_info &info, int r);

// The fitted slice (s.count x t.count, s fastest) from the fine one (fine_slice_info's counts),
// clamped at 0 (slab samples are >= 0).
void fit_slice(const drr_slab_info &info, int r, const float *fine, float *out);

}  // namespace drr::tools
