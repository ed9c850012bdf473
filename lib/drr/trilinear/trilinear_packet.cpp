// SPDX-License-Identifier: Apache-2.0
#include "drr/trilinear/trilinear_packet.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "drr/trilinear/trilinear.hpp"
#include "drr/trilinear/trilinear_ray.hpp"

#define DRR_TRILINEAR_KERNEL native
#include "drr/trilinear/trilinear_kernel.hpp"
#undef DRR_TRILINEAR_KERNEL

namespace drr {
namespace {

using namespace trilinear_detail;

// Samples whose exact position lies this far (voxels) inside the outermost voxel centres need no
// clamping: the kernel's float position is within 2^-22 of the largest coordinate it adds up (the
// first sample's, the path since, the position; a few diagonals of at most 16384 voxels wherever
// a sample is taken whole), below 1/80 voxel.
constexpr double unclamped_margin = 1.0 / 64.0;
constexpr double max_diagonal_voxels = 16384.0;
constexpr double max_steps = 4194304.0;  // 2^22: sample indices stay exact in float

}  // namespace

bool trilinear_packet_supported(const VoxelGrid &grid, double step_mm) {
    if (!(step_mm > 0.0) || grid.dims[0] < 2) return false;
    // Offsets: 32-bit, and exact in float within a slice.
    const double voxels = double(grid.dims[0]) * double(grid.dims[1]) * double(grid.dims[2]);
    if (voxels > 2147483647.0 || double(grid.dims[0]) * double(grid.dims[1]) > 16777216.0) return false;
    double diagonal_mm = 0.0, diagonal_voxels = 0.0;
    for (int a = 0; a < 3; ++a) {
        const double extent = double(grid.dims[a]) * grid.spacing_mm[a];
        diagonal_mm += extent * extent;
        diagonal_voxels += double(grid.dims[a]) * double(grid.dims[a]);
    }
    return std::sqrt(diagonal_voxels) <= max_diagonal_voxels && std::sqrt(diagonal_mm) / step_mm <= max_steps;
}

TrilinearFan prepare_trilinear_fan(const VoxelGrid &grid, const IndexBox &clip, double step_mm,
                                   const double source[3]) {
    TrilinearFan fan;
    fan.grid = &grid;
    fan.clip = clip;
    fan.packets = !clip.empty() && trilinear_packet_supported(grid, step_mm);
    fan.wide = fan.packets && trilinear_detail::avx2_kernel_available();
    GridConstants &g = fan.constants;
    g.mu_of_hu = grid.voxel_type == VoxelType::i16_hu ? grid.mu_of_hu : nullptr;
    for (int a = 0; a < 3; ++a) {
        g.top[a] = float(grid.dims[a] - 1);
        g.last_cell[a] = float(grid.dims[a] > 1 ? grid.dims[a] - 2 : 0);
    }
    g.stride_y = float(grid.stride[1]);
    g.stride_z = float(grid.stride[2]);
    g.stride_z_int = std::uint32_t(grid.stride[2]);
    g.up_y = grid.dims[1] > 1 ? grid.stride[1] : 0;
    g.up_z = grid.dims[2] > 1 ? grid.stride[2] : 0;
    g.float_offsets = double(grid.stride[2]) * double(grid.dims[2]) <= 16777216.0;
    SourcePlan &s = fan.source;
    s.faces = source_faces(grid, clip, source);
    s.unclamped = box_faces(grid, grid.whole(), -unclamped_margin, source);
    s.any_unclamped = grid.dims[0] > 1 && grid.dims[1] > 1 && grid.dims[2] > 1;
    // Samples from..to lie within half a step of the tissue interval, so inside the clip box
    // widened by 1.5 voxels and half a step: where that stays inside the unclamped box, the axis
    // cuts none of them.
    s.any_bound = false;
    for (int a = 0; a < 3; ++a) {
        const double slack = 1.5 + 0.5 * step_mm / grid.spacing_mm[a] + 2.0 * unclamped_margin;
        s.bounds[a] = !(double(clip.lo[a]) - slack >= 0.0 && double(clip.hi[a]) + slack <= double(grid.dims[a] - 1));
        s.any_bound = s.any_bound || s.bounds[a];
    }
    s.step = step_mm;
    s.per_mm = 1.0 / step_mm;
    for (int a = 0; a < 3; ++a) {
        s.mm[a] = source[a];
        s.voxels[a] = (source[a] - grid.origin_mm[a]) / grid.spacing_mm[a];
        s.spacing[a] = grid.spacing_mm[a];
    }
    return fan;
}

void trilinear_line_integrals(const TrilinearFan &fan, const double (*targets)[3], int count, double *integrals) {
    if (count <= 0) return;
    if (count > trilinear_packet_rays) count = trilinear_packet_rays;
    if (!fan.packets) {
        for (int r = 0; r < count; ++r)
            integrals[r] = trilinear_line_integral(*fan.grid, fan.clip, fan.source.step, fan.source.mm, targets[r]);
        return;
    }
    if (fan.wide)
        trilinear_detail::integrate_avx2(fan, targets, count, integrals);
    else
        native::integrate(fan, targets, count, integrals);
}

void trilinear_line_integrals(const VoxelGrid &grid, const IndexBox &clip, double step_mm, const double source[3],
                              const double (*targets)[3], int count, double *integrals) {
    trilinear_line_integrals(prepare_trilinear_fan(grid, clip, step_mm, source), targets, count, integrals);
}

void trilinear_image_row(const TrilinearFan &fan, const RayFan &image, int b, int a0, int a1, float *row) {
    for (int a = a0; a < a1; a += trilinear_packet_rays) {
        const int count = std::min(trilinear_packet_rays, a1 - a);
        double targets[trilinear_packet_rays][3];
        double integrals[trilinear_packet_rays];
        for (int r = 0; r < count; ++r)
            for (int i = 0; i < 3; ++i)  // image.pixel(a + r, b), as Eigen evaluates it
                targets[r][i] =
                    image.first_pixel[i] + double(a + r) * image.col_step[i] + double(b) * image.row_step[i];
        trilinear_line_integrals(fan, targets, count, integrals);
        for (int r = 0; r < count; ++r) row[a + r] = float(integrals[r]);
    }
}

}  // namespace drr
