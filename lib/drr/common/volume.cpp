// SPDX-License-Identifier: Apache-2.0
#include "drr/common/volume.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "drr/common/calibration.hpp"

namespace drr {
namespace {

// Grows `box` to hold every voxel of row (j, k) for which `is_tissue` holds.
template <typename Voxel, typename IsTissue>
void grow_by_row(const Voxel *row, int nx, int j, int k, IsTissue is_tissue, IndexBox *box) {
    int first = 0;
    while (first < nx && !is_tissue(row[first])) ++first;
    if (first == nx) return;
    int last = nx - 1;
    while (!is_tissue(row[last])) --last;
    box->lo[0] = std::min(box->lo[0], first);
    box->hi[0] = std::max(box->hi[0], last);
    box->lo[1] = std::min(box->lo[1], j);
    box->hi[1] = std::max(box->hi[1], j);
    box->lo[2] = std::min(box->lo[2], k);
    box->hi[2] = std::max(box->hi[2], k);
}

IndexBox empty_box_to_grow(const VoxelGrid &grid) {
    IndexBox box;
    for (int a = 0; a < 3; ++a) {
        box.lo[a] = grid.dims[a];
        box.hi[a] = -1;
    }
    return box;
}

Status scan_hu(const VoxelGrid &grid, double air_threshold_hu, IndexBox *out) {
    // mu > mu(threshold) <=> HU > threshold, and mu > 0 <=> HU > -1000.
    const double keep_above = std::max(air_threshold_hu, -1000.0);
    const auto *voxels = static_cast<const std::int16_t *>(grid.voxels);
    const auto is_tissue = [keep_above](std::int16_t hu) { return double(hu) > keep_above; };
    IndexBox box = empty_box_to_grow(grid);
    for (int k = 0; k < grid.dims[2]; ++k)
        for (int j = 0; j < grid.dims[1]; ++j)
            grow_by_row(voxels + j * grid.stride[1] + k * grid.stride[2], grid.dims[0], j, k, is_tissue, &box);
    *out = box;
    return Status::ok;
}

Status scan_mu(const VoxelGrid &grid, double keep_above_mu, IndexBox *out) {
    const auto *voxels = static_cast<const float *>(grid.voxels);
    const std::ptrdiff_t count = grid.stride[2] * grid.dims[2];
    bool finite = true;
    bool non_negative = true;
    bool bounded = true;
    for (std::ptrdiff_t n = 0; n < count; ++n) {
        finite = finite && std::isfinite(voxels[n]);
        non_negative = non_negative && !(voxels[n] < 0.0f);
        bounded = bounded && !(double(voxels[n]) > max_mu_per_mm);
    }
    if (!finite) return Status::not_finite;
    if (!non_negative) return Status::argument;
    if (!bounded) return Status::range;  // not an attenuation: a line integral could overflow a float
    const auto is_tissue = [keep_above_mu](float mu) { return double(mu) > keep_above_mu; };
    IndexBox box = empty_box_to_grow(grid);
    for (int k = 0; k < grid.dims[2]; ++k)
        for (int j = 0; j < grid.dims[1]; ++j)
            grow_by_row(voxels + j * grid.stride[1] + k * grid.stride[2], grid.dims[0], j, k, is_tissue, &box);
    *out = box;
    return Status::ok;
}

// The direction of `desc` as the grid holds it: all zero is the identity; else finite and
// orthonormal within direction_tolerance (a mirrored axis allowed).
Status read_direction(const VolumeDesc &desc, VoxelGrid *grid) {
    const double *d = desc.direction;
    if (std::all_of(d, d + 9, [](double x) { return x == 0.0; })) return Status::ok;  // the grid's identity
    if (!std::all_of(d, d + 9, [](double x) { return std::isfinite(x); })) return Status::not_finite;
    for (int p = 0; p < 3; ++p)
        for (int q = p; q < 3; ++q) {
            const double dot = d[p] * d[q] + d[3 + p] * d[3 + q] + d[6 + p] * d[6 + q];
            if (std::abs(dot - (p == q ? 1.0 : 0.0)) > direction_tolerance) return Status::geometry;
        }
    std::copy(d, d + 9, grid->direction);
    const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    grid->axis_aligned = std::equal(d, d + 9, identity);
    return Status::ok;
}

// The CT-frame point at grid-frame offset `g` (mm) from the origin voxel.
void ct_point(const VoxelGrid &grid, const double g[3], double out[3]) {
    for (int r = 0; r < 3; ++r)
        out[r] = grid.origin_mm[r] + grid.direction[3 * r] * g[0] + grid.direction[3 * r + 1] * g[1] +
                 grid.direction[3 * r + 2] * g[2];
}

// Calls visit(x) for the CT-frame point x of each of the 8 corners of the voxel faces of `box`.
template <typename Visit>
void for_each_corner(const VoxelGrid &grid, const IndexBox &box, Visit visit) {
    for (int corner = 0; corner < 8; ++corner) {
        double g[3], x[3];
        for (int a = 0; a < 3; ++a)
            g[a] = ((corner >> a) & 1 ? double(box.hi[a]) + 0.5 : double(box.lo[a]) - 0.5) * grid.spacing_mm[a];
        ct_point(grid, g, x);
        visit(x);
    }
}

}  // namespace

double VoxelGrid::min_spacing() const { return std::min(spacing_mm[0], std::min(spacing_mm[1], spacing_mm[2])); }

double VoxelGrid::diagonal_mm() const {
    double squared = 0.0;
    for (int a = 0; a < 3; ++a) squared += (double(dims[a]) * spacing_mm[a]) * (double(dims[a]) * spacing_mm[a]);
    return std::sqrt(squared);
}

Status make_voxel_grid(const VolumeDesc &desc, VoxelGrid *out) {
    if (desc.voxels == nullptr) return Status::argument;
    if (desc.voxel_type != VoxelType::i16_hu && desc.voxel_type != VoxelType::f32_mu) return Status::argument;
    for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(desc.spacing_mm[a]) || !std::isfinite(desc.origin_mm[a])) return Status::not_finite;
        if (desc.dims[a] < 1 || !(desc.spacing_mm[a] >= min_spacing_mm)) return Status::argument;
        const double far_face = desc.origin_mm[a] + double(desc.dims[a]) * desc.spacing_mm[a];
        if (std::abs(desc.origin_mm[a]) > max_coordinate_mm || std::abs(far_face) > max_coordinate_mm)
            return Status::argument;
    }
    if (!std::isfinite(desc.mu_water_per_mm) || !std::isfinite(desc.air_threshold_hu)) return Status::not_finite;
    if (desc.mu_water_per_mm < 0.0) return Status::argument;
    if (desc.mu_water_per_mm > max_mu_water_per_mm) return Status::range;
    // Voxel offsets must fit a ptrdiff_t, and so must their count in bytes.
    const double voxel_count = double(desc.dims[0]) * double(desc.dims[1]) * double(desc.dims[2]);
    if (voxel_count * 4.0 > 9.0e15) return Status::argument;

    VoxelGrid grid;
    for (int a = 0; a < 3; ++a) {
        grid.dims[a] = desc.dims[a];
        grid.spacing_mm[a] = desc.spacing_mm[a];
        grid.origin_mm[a] = desc.origin_mm[a];
        grid.per_mm[a] = 1.0 / desc.spacing_mm[a];
    }
    const Status direction = read_direction(desc, &grid);
    if (direction != Status::ok) return direction;
    bool corners_in_range = true;
    for_each_corner(grid, grid.whole(), [&corners_in_range](const double x[3]) {
        for (int a = 0; a < 3; ++a) corners_in_range = corners_in_range && std::abs(x[a]) <= max_coordinate_mm;
    });
    if (!corners_in_range) return Status::argument;
    grid.voxel_type = desc.voxel_type;
    grid.voxels = desc.voxels;
    const double mu_water = desc.mu_water_per_mm > 0.0 ? desc.mu_water_per_mm : default_mu_water_per_mm;
    grid.mu_per_value = desc.voxel_type == VoxelType::i16_hu ? mu_water / 1000.0 : 1.0;
    grid.stride[0] = 1;
    grid.stride[1] = std::ptrdiff_t(desc.dims[0]);
    grid.stride[2] = std::ptrdiff_t(desc.dims[0]) * desc.dims[1];
    *out = grid;
    return Status::ok;
}

IndexBox scan_calibrated_voxels(const VoxelGrid &grid, double keep_above_mu) {
    const auto *voxels = static_cast<const std::int16_t *>(grid.voxels);
    const float *mu_of_hu = grid.mu_of_hu;
    const auto is_tissue = [mu_of_hu, keep_above_mu](std::int16_t hu) {
        return double(mu_of_hu[int(hu) + calibration_table_offset]) > keep_above_mu;
    };
    IndexBox box = empty_box_to_grow(grid);
    for (int k = 0; k < grid.dims[2]; ++k)
        for (int j = 0; j < grid.dims[1]; ++j)
            grow_by_row(voxels + j * grid.stride[1] + k * grid.stride[2], grid.dims[0], j, k, is_tissue, &box);
    return box;
}

Status scan_voxels(const VoxelGrid &grid, double air_threshold_hu, double mu_water_per_mm, IndexBox *out) {
    if (grid.voxel_type == VoxelType::i16_hu) return scan_hu(grid, air_threshold_hu, out);
    const double keep_above_mu = mu_water_per_mm * std::max(0.0, 1.0 + air_threshold_hu / 1000.0);
    return scan_mu(grid, keep_above_mu, out);
}

void box_in_mm(const VoxelGrid &grid, const IndexBox &box, double low[3], double high[3]) {
    for (int a = 0; a < 3; ++a) {
        low[a] = grid.origin_mm[a] + (double(box.lo[a]) - 0.5) * grid.spacing_mm[a];
        high[a] = grid.origin_mm[a] + (double(box.hi[a]) + 0.5) * grid.spacing_mm[a];
    }
}

void box_in_ct(const VoxelGrid &grid, const IndexBox &box, double low[3], double high[3]) {
    if (grid.axis_aligned) return box_in_mm(grid, box, low, high);
    for (int a = 0; a < 3; ++a) {
        low[a] = HUGE_VAL;
        high[a] = -HUGE_VAL;
    }
    for_each_corner(grid, box, [low, high](const double x[3]) {
        for (int a = 0; a < 3; ++a) {
            low[a] = std::min(low[a], x[a]);
            high[a] = std::max(high[a], x[a]);
        }
    });
}

}  // namespace drr
