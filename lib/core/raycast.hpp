#pragma once
// Line integrals of one ray through a voxel grid. Both kernels clip the segment from `source`
// to `target` (CT frame, mm) to `clip`, a box of voxels outside which every voxel is taken as
// air, and return the integral of mu along the segment (dimensionless). A ray that misses the
// box costs a few dozen flops and returns exactly 0.
#include "volume.hpp"

namespace drr {

// Exact radiological path: Siddon's plane crossings walked incrementally (Jacobs et al.).
// Plane crossings are computed from the whole grid's planes, never from the clip box, so a
// clip box that leaves out only zero-mu voxels gives bitwise the same result as the whole grid.
double siddon_line_integral(const VoxelGrid &grid, const IndexBox &clip, const double source[3],
                            const double target[3]);

// Fixed-step trilinear sampling, midpoint rule: samples sit at (k + 1/2) * step_mm from the
// source, each weighted by the length of its step inside the volume box. Samples are fixed by
// the ray alone; the clip box only skips samples whose trilinear stencil is all air. One ray at a
// time, in double: the reference for the packet kernel (trilinear_packet.hpp), which renders.
double trilinear_line_integral(const VoxelGrid &grid, const IndexBox &clip, double step_mm, const double source[3],
                               const double target[3]);

}  // namespace drr
