// SPDX-License-Identifier: Apache-2.0
#pragma once
// Small helpers shared by the core tests: voxel grids in memory and closed-form chord lengths.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "drr/common/volume.hpp"

namespace drr::test {

// A volume of constant `inside` over voxel box [lo, hi] and `outside` elsewhere.
template <typename Voxel>
std::vector<Voxel> box_voxels(const std::array<int, 3> &dims, const std::array<int, 3> &lo,
                              const std::array<int, 3> &hi, Voxel inside, Voxel outside) {
    std::vector<Voxel> v(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2], outside);
    for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
            for (int i = lo[0]; i <= hi[0]; ++i) v[(std::size_t(k) * dims[1] + j) * dims[0] + i] = inside;
    return v;
}

inline VolumeDesc describe(const std::array<int, 3> &dims, const std::array<double, 3> &spacing,
                           const std::array<double, 3> &origin, VoxelType type, const void *voxels) {
    VolumeDesc d;
    for (int a = 0; a < 3; ++a) {
        d.dims[a] = dims[a];
        d.spacing_mm[a] = spacing[a];
        d.origin_mm[a] = origin[a];
    }
    d.voxel_type = type;
    d.voxels = voxels;
    return d;
}

inline VoxelGrid grid_of(const VolumeDesc &d) {
    VoxelGrid g;
    REQUIRE(make_voxel_grid(d, &g) == Status::ok);
    return g;
}

// Length of the segment p0 -> p1 inside the axis-aligned box [lo, hi] (mm), in double.
inline double chord_length(const double p0[3], const double p1[3], const double lo[3], const double hi[3]) {
    double t0 = 0.0, t1 = 1.0;
    for (int a = 0; a < 3; ++a) {
        const double d = p1[a] - p0[a];
        if (d == 0.0) {
            if (p0[a] < lo[a] || p0[a] > hi[a]) return 0.0;
            continue;
        }
        double ta = (lo[a] - p0[a]) / d, tb = (hi[a] - p0[a]) / d;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    if (t1 <= t0) return 0.0;
    const double len = std::sqrt((p1[0] - p0[0]) * (p1[0] - p0[0]) + (p1[1] - p0[1]) * (p1[1] - p0[1]) +
                                 (p1[2] - p0[2]) * (p1[2] - p0[2]));
    return (t1 - t0) * len;
}

// CT-frame extent of voxel box [lo, hi].
inline void box_extent(const VoxelGrid &g, const std::array<int, 3> &lo, const std::array<int, 3> &hi,
                       double out_lo[3], double out_hi[3]) {
    for (int a = 0; a < 3; ++a) {
        out_lo[a] = g.origin_mm[a] + (lo[a] - 0.5) * g.spacing_mm[a];
        out_hi[a] = g.origin_mm[a] + (hi[a] + 0.5) * g.spacing_mm[a];
    }
}

}  // namespace drr::test
