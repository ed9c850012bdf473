// SPDX-License-Identifier: Apache-2.0
#pragma once
// The CT as the ray-casting kernels read it, and the tight box of its non-air voxels.
#include <cstddef>
#include <cstdint>

#include "drr/common/status.hpp"
#include "drr/common/types.hpp"

namespace drr {

// Inclusive voxel index ranges; empty when lo > hi on any axis.
struct IndexBox {
    int lo[3] = {0, 0, 0};
    int hi[3] = {-1, -1, -1};

    bool empty() const { return lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]; }
};

// A validated, borrowed voxel grid. Kernels integrate "kernel values" (HU + 1000 clamped at 0
// for int16 HU, mu as is for float) and multiply the sum by `mu_per_value` once per ray.
// Kernels work in the grid frame: the CT frame turned about the origin voxel so that the voxel
// axes are its axes, where voxel (i, j, k) is centred at origin + (i*sx, j*sy, k*sz). Rays are
// moved there once per image (geometry.hpp: fan_in_grid).
struct VoxelGrid {
    int dims[3] = {0, 0, 0};
    double spacing_mm[3] = {0, 0, 0};
    double origin_mm[3] = {0, 0, 0};  // centre of voxel (0, 0, 0), the same point in both frames
    // The voxel axes in the CT frame: row-major, columns e_i, e_j, e_k (drr_volume.direction).
    double direction[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    bool axis_aligned = true;         // direction is exactly the identity: the grid frame is the CT frame
    double per_mm[3] = {0, 0, 0};     // 1 / spacing
    VoxelType voxel_type = VoxelType::i16_hu;
    const void *voxels = nullptr;
    double mu_per_value = 0.0;
    // int16 voxels with a calibration curve: mu per mm of each HU, table[hu + 32768]
    // (calibration.hpp), and mu_per_value 1. Set in the copy a render works on, never in the
    // context's own grid (a context holds no pointers into itself).
    const float *mu_of_hu = nullptr;
    std::ptrdiff_t stride[3] = {0, 0, 0};  // in voxels: 1, nx, nx * ny

    IndexBox whole() const { return IndexBox{{0, 0, 0}, {dims[0] - 1, dims[1] - 1, dims[2] - 1}}; }
    double min_spacing() const;
    double diagonal_mm() const;  // of the volume box
};

// Kernel value of an int16 HU voxel: HU + 1000, clamped at 0 (mu / (mu_water / 1000)), 0..33767.
inline std::int64_t hu_shifted(std::int16_t hu) {
    const std::int64_t shifted = std::int64_t(hu) + 1000;
    return shifted > 0 ? shifted : 0;
}
inline float hu_kernel_value(std::int16_t hu) { return float(hu_shifted(hu)); }

// Checks the description (not the voxels) and builds the grid.
Status make_voxel_grid(const VolumeDesc &desc, VoxelGrid *out);

// One pass over the voxels: refuses non-finite (not_finite) or negative (argument) float mu, and
// finds the tight box of voxels whose mu is above the air threshold of `desc`.
// Writes *out only on success; an all-air volume gives an empty box.
Status scan_voxels(const VoxelGrid &grid, double air_threshold_hu, double mu_water_per_mm, IndexBox *out);

// The same for int16 voxels read through grid.mu_of_hu: tissue is what has mu above keep_above_mu.
IndexBox scan_calibrated_voxels(const VoxelGrid &grid, double keep_above_mu);

// The box in mm (voxel faces) of the voxels in `box`, in the grid frame.
void box_in_mm(const VoxelGrid &grid, const IndexBox &box, double low[3], double high[3]);

// The smallest CT-frame box holding the voxels of `box` (their box turned by the direction).
void box_in_ct(const VoxelGrid &grid, const IndexBox &box, double low[3], double high[3]);

}  // namespace drr
