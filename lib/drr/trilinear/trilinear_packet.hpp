// SPDX-License-Identifier: Apache-2.0
#pragma once
// Trilinear line integrals of packets of neighbouring rays from one source, integrated in lockstep
// with GCC/Clang vector extensions. The samples, their weights and the clamped field are those of
// trilinear_line_integral() (the scalar reference: rays are planned with the same functions, bit
// for bit); positions and interpolation run in float, so the two agree to float rounding. A ray's
// result depends on the ray alone: not on its packet-mates, the packet size, the thread count or
// the clip box (beyond skipping all-air samples). Every lane computes its own samples with
// lane-wise operations, in the order of its sample index, and sums them in blocks fixed by the
// sample index from the source.
#include <cstddef>
#include <cstdint>

#include "drr/common/geometry.hpp"
#include "drr/common/volume.hpp"
#include "drr/trilinear/trilinear_ray.hpp"

namespace drr {

// Rays per call at most (one row of a render tile).
inline constexpr int trilinear_packet_rays = 8;

namespace trilinear_detail {

// The grid as the packet kernel reads it.
// An int16 HU voxel read through a calibration curve's table (VoxelGrid::mu_of_hu): the kernel's
// third voxel type, laid out as the int16 it is.
struct CalibratedHu {
    std::int16_t hu;
};
static_assert(sizeof(CalibratedHu) == sizeof(std::int16_t), "read in place of the int16 voxels");

struct GridConstants {
    const float *mu_of_hu;  // CalibratedHu voxels: mu of every HU (calibration.hpp); else nullptr
    float top[3];        // n - 1: the outermost voxel centre
    float last_cell[3];  // max(n - 2, 0): lower corner of the outermost stencil
    float stride_y, stride_z;
    std::uint32_t stride_z_int;
    std::ptrdiff_t up_y, up_z;  // offset of the upper neighbour along y, z (0 for one voxel)
    bool float_offsets;         // at most 2^24 voxels: offsets are exact in float
};

// The source of the rays, relative to the grid.
struct SourcePlan {
    SourceFaces faces;
    BoxFaces unclamped;   // box of the samples that need no clamping
    bool any_unclamped;   // false for a grid one voxel thick along some axis
    bool bounds[3];       // axes along which that box may cut the samples that read tissue
    bool any_bound;
    double step, per_mm;  // mm, 1 / mm
    double mm[3];         // the source
    double voxels[3];     // the source in voxel coordinates
    double spacing[3];
};

}  // namespace trilinear_detail

struct TrilinearFan;

namespace trilinear_detail {

// The packet kernel compiled for AVX2 (trilinear_packet_avx2.cpp), for builds whose baseline lacks it:
// whether this CPU runs it, and the kernel. It gives the same bits as the baseline kernel.
bool avx2_kernel_available();
void integrate_avx2(const TrilinearFan &fan, const double (*targets)[3], int count, double *integrals);

}  // namespace trilinear_detail

// What the rays of one image share: set up once per image, read by every thread.
struct TrilinearFan {
    const VoxelGrid *grid = nullptr;
    IndexBox clip;
    bool packets = false;  // false: the scalar reference integrates every ray
    bool wide = false;     // the packet kernel compiled for AVX2, chosen at run time
    trilinear_detail::GridConstants constants;
    trilinear_detail::SourcePlan source;
};

// The packet kernel takes grids with at least 2 voxels along x, at most 2^24 voxels in a slice and
// 2^31 - 1 in all, a diagonal of at most 16384 voxels and 2^22 steps; TrilinearFan::packets says
// whether it runs. Which kernel runs depends on grid, clip box and step alone.
bool trilinear_packet_supported(const VoxelGrid &grid, double step_mm);

TrilinearFan prepare_trilinear_fan(const VoxelGrid &grid, const IndexBox &clip, double step_mm,
                                   const double source[3]);

// Integrals of the `count` (0..trilinear_packet_rays) rays from the fan's source to targets[r]
// (CT frame, mm), written to integrals[r].
void trilinear_line_integrals(const TrilinearFan &fan, const double (*targets)[3], int count, double *integrals);

// The same, preparing the fan for this call alone.
void trilinear_line_integrals(const VoxelGrid &grid, const IndexBox &clip, double step_mm, const double source[3],
                              const double (*targets)[3], int count, double *integrals);

// Pixels a0..a1-1 of row b of `image` (row[a0..a1-1]), rays from the source `fan` was prepared
// for, in packets of trilinear_packet_rays.
void trilinear_image_row(const TrilinearFan &fan, const RayFan &image, int b, int a0, int a1, float *row);

}  // namespace drr
