// SPDX-License-Identifier: Apache-2.0
#pragma once
// The line integral of one ray through a voxel grid by the exact radiological path. The kernel
// clips the segment from `source` to `target` (CT frame, mm) to `clip`, a box of voxels outside
// which every voxel is taken as air, and returns the integral of mu along the segment
// (dimensionless). A ray that misses the box costs a few dozen flops and returns exactly 0.
#include "drr/common/volume.hpp"

namespace drr {

// Siddon's plane crossings walked incrementally (Jacobs et al.). Plane crossings are computed
// from the whole grid's planes, never from the clip box, so a clip box that leaves out only
// zero-mu voxels gives bitwise the same result as the whole grid.
double siddon_line_integral(const VoxelGrid &grid, const IndexBox &clip, const double source[3],
                            const double target[3]);

}  // namespace drr
