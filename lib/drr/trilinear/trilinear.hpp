// SPDX-License-Identifier: Apache-2.0
#pragma once
// The line integral of one ray through a voxel grid by fixed-step trilinear sampling. The kernel
// clips the segment from `source` to `target` (CT frame, mm) to `clip`, a box of voxels outside
// which every voxel is taken as air, and returns the integral of mu along the segment
// (dimensionless). A ray that misses the box costs a few dozen flops and returns exactly 0.
#include "drr/common/volume.hpp"

namespace drr {

// Midpoint rule: samples sit at (k + 1/2) * step_mm from the source, each weighted by the length
// of its step inside the volume box. Samples are fixed by the ray alone; the clip box only skips
// samples whose trilinear stencil is all air. One ray at a time, in double: the reference for the
// packet kernel (trilinear_packet.hpp), which renders.
double trilinear_line_integral(const VoxelGrid &grid, const IndexBox &clip, double step_mm, const double source[3],
                               const double target[3]);

}  // namespace drr
