// SPDX-License-Identifier: Apache-2.0
#include "phantom/fine_detail.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "phantom/grid.hpp"
#include "phantom/inserts.hpp"

namespace drr::phantom {

namespace {

constexpr double cylinder_radius = 100.0;
constexpr double cylinder_y_lo = -110.0, cylinder_y_hi = 110.0;

// A plate: thickness_vox voxel layers along `normal`, starting shift_vox layers after the one at
// at_mm, so that it stays that many voxels thick (and a line pair that many voxels apart) at any
// spacing; along the other two axes a box [lo, hi) in mm.
struct Plate {
    int normal;                   // 0 x, 1 y, 2 z
    double at_mm;
    int shift_vox, thickness_vox;
    std::array<double, 3> lo, hi; // the other two axes' extents (the normal's entry unused)
    int hu;
};
constexpr Plate plates[] = {
    {0, -50.0, 0, 1, {0, -60, 0}, {0, 60, 60}, 1500},      // sagittal
    {2, 70.0, 0, 2, {-40, -60, 0}, {20, 60, 0}, 1000},     // coronal
    {1, 80.0, 0, 1, {-60, 0, -60}, {60, 0, 60}, 2000},     // axial
    {0, 20.0, 0, 1, {0, -100, -40}, {0, -70, 40}, 2000},   // line pair, first
    {0, 20.0, 3, 1, {0, -100, -40}, {0, -70, 40}, 2000},   // line pair, second
};

// Fraction of the voxel column's cross-section (sub-samples in x and z) inside the cylinder's
// circle; the cylinder is uniform along y, so one fraction serves the whole column.
double circle_fraction(double x, double z, double sx, double sz) {
    constexpr double r2 = cylinder_radius * cylinder_radius;
    const double half_diagonal = 0.5 * std::sqrt(sx * sx + sz * sz);
    const double r = std::sqrt(x * x + z * z);
    if (r + half_diagonal < cylinder_radius) return 1.0;
    if (r - half_diagonal > cylinder_radius) return 0.0;
    constexpr int n = detail::insert_subsamples;
    int inside = 0;
    for (int qz = 0; qz < n; ++qz)
        for (int qx = 0; qx < n; ++qx) {
            const double px = x + ((qx + 0.5) / n - 0.5) * sx, pz = z + ((qz + 0.5) / n - 0.5) * sz;
            if (px * px + pz * pz <= r2) ++inside;
        }
    return inside / double(n * n);
}

}  // namespace

const std::array<DetailSphere, 10> &detail_spheres() {
    static const std::array<DetailSphere, 10> spheres{{
        {{40, -40, -30}, 2, 2000},  {{40, -20, -30}, 3, 2000},  {{40, 0, -30}, 4, 2000},
        {{40, 20, -30}, 5, 2000},   {{40, 40, -30}, 6, 2000},   {{-60, -40, -60}, 2, 1000},
        {{-60, -20, -60}, 3, 1000}, {{-60, 0, -60}, 4, 1000},   {{-60, 20, -60}, 5, 1000},
        {{-60, 40, -60}, 6, 1000},
    }};
    return spheres;
}

ct::Volume make_detail_phantom(std::array<int, 3> dims, std::array<double, 3> spacing_mm,
                               std::array<double, 3> origin_mm) {
    detail::check_grid("make_detail_phantom", dims, spacing_mm);
    for (double v : origin_mm)
        if (!std::isfinite(v)) throw std::invalid_argument("make_detail_phantom: origin must be finite");
    ct::Volume vol;
    vol.dims = dims;
    vol.spacing_mm = spacing_mm;
    vol.origin_mm = origin_mm;
    vol.kind = ct::VoxelKind::i16;
    vol.i16.assign(vol.voxel_count(), std::int16_t(-1000));
    const auto &o = origin_mm;
    const auto &s = spacing_mm;
    const std::size_t nx = std::size_t(dims[0]), slice = nx * std::size_t(dims[1]);

    // The water cylinder: air (-1000) mixed with water (0) by the column's inside fraction.
    const detail::IndexRange ys = detail::voxels_of({{0, cylinder_y_lo, 0}, {0, cylinder_y_hi, 0}}, dims, s, o);
    for (int k = 0; k < dims[2]; ++k)
        for (int i = 0; i < dims[0]; ++i) {
            const double f = circle_fraction(o[0] + i * s[0], o[2] + k * s[2], s[0], s[2]);
            if (f == 0.0) continue;
            const std::int16_t hu = detail::clamp_hu(-1000.0 * (1.0 - f));
            for (int j = ys.first[1]; j < ys.last[1]; ++j) vol.i16[std::size_t(k) * slice + std::size_t(j) * nx + std::size_t(i)] = hu;
        }

    for (const Plate &p : plates) {
        const std::size_t n = std::size_t(p.normal);
        detail::IndexRange r = detail::voxels_of({p.lo, p.hi}, dims, s, o);
        // Along the normal by index: the first layer is the voxel whose centre lies in
        // [at, at + spacing), then thickness_vox layers, whatever rounding does to `at`.
        const int first = int(std::clamp(std::ceil((p.at_mm - o[n]) / s[n]), -1e9, 1e9)) + p.shift_vox;
        r.first[n] = std::max(0, std::min(dims[n], first));
        r.last[n] = std::max(0, std::min(dims[n], first + p.thickness_vox));
        for (int k = r.first[2]; k < r.last[2]; ++k)
            for (int j = r.first[1]; j < r.last[1]; ++j)
                for (int i = r.first[0]; i < r.last[0]; ++i)
                    vol.i16[std::size_t(k) * slice + std::size_t(j) * nx + std::size_t(i)] = std::int16_t(p.hu);
    }

    for (const DetailSphere &sp : detail_spheres()) {
        const detail::Vec3 c{sp.centre_mm[0], sp.centre_mm[1], sp.centre_mm[2]};
        detail::paint_tube(vol, detail::make_tube(c, c, 0.5 * sp.diameter_mm, 0.5 * sp.diameter_mm), sp.hu);
    }
    return vol;
}

}  // namespace drr::phantom
