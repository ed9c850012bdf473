// SPDX-License-Identifier: Apache-2.0
#include "phantom/box.hpp"

#include "phantom/grid.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace drr::phantom {

namespace {

const char *const axis_name[3] = {"x", "y", "z"};

void check_value(const char *what, double v, ct::VoxelKind kind) {
    if (!std::isfinite(v)) throw std::invalid_argument(std::string("make_box_phantom: ") + what + " must be finite");
    if (kind == ct::VoxelKind::i16 && (v != std::floor(v) || v < -32768.0 || v > 32767.0))
        throw std::invalid_argument(std::string("make_box_phantom: ") + what +
                                    " must be an integer HU in [-32768, 32767] for i16 voxels, got " + std::to_string(v));
}

// One compact bump: amplitude * (1 - r^2)^3 for r = |u - c| / radius < 1, in coordinates u
// normalised to [-1, 1] across the volume box.
struct Bump {
    double cx, cy, cz, radius, amplitude;
};
// Supports reach at most 0.85 from the centre, leaving the outer 7.5% of the box at exactly 0.
constexpr Bump bumps[] = {
    {0.00, 0.00, 0.00, 0.80, 0.0150},
    {0.30, 0.15, -0.10, 0.45, 0.0080},
    {-0.30, -0.25, 0.20, 0.50, 0.0070},
    {0.10, -0.35, -0.30, 0.40, 0.0060},
};

}  // namespace

ct::Volume make_box_phantom(std::array<int, 3> dims, std::array<double, 3> spacing_mm, std::array<double, 3> origin_mm,
                            std::array<int, 3> box_lo, std::array<int, 3> box_hi, double value, ct::VoxelKind kind,
                            double background) {
    detail::check_grid("make_box_phantom", dims, spacing_mm);
    for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(origin_mm[a]))
            throw std::invalid_argument(std::string("make_box_phantom: origin along ") + axis_name[a] + " must be finite");
        if (box_lo[a] < 0 || box_hi[a] >= dims[a] || box_lo[a] > box_hi[a])
            throw std::invalid_argument(std::string("make_box_phantom: box along ") + axis_name[a] + " is [" +
                                        std::to_string(box_lo[a]) + ", " + std::to_string(box_hi[a]) +
                                        "], must satisfy 0 <= lo <= hi <= " + std::to_string(dims[a] - 1));
    }
    check_value("value", value, kind);
    check_value("background", background, kind);

    ct::Volume vol;
    vol.dims = dims;
    vol.spacing_mm = spacing_mm;
    vol.origin_mm = origin_mm;
    vol.kind = kind;
    const std::size_t n = vol.voxel_count();
    if (kind == ct::VoxelKind::i16)
        vol.i16.assign(n, std::int16_t(background));
    else
        vol.f32.assign(n, float(background));
    for (int k = box_lo[2]; k <= box_hi[2]; ++k)
        for (int j = box_lo[1]; j <= box_hi[1]; ++j)
            for (int i = box_lo[0]; i <= box_hi[0]; ++i) {
                const std::size_t idx = (std::size_t(k) * std::size_t(dims[1]) + std::size_t(j)) * std::size_t(dims[0]) + std::size_t(i);
                if (kind == ct::VoxelKind::i16)
                    vol.i16[idx] = std::int16_t(value);
                else
                    vol.f32[idx] = float(value);
            }
    return vol;
}

std::array<double, 6> box_extent_mm(std::array<double, 3> spacing_mm, std::array<double, 3> origin_mm,
                                    std::array<int, 3> box_lo, std::array<int, 3> box_hi) {
    std::array<double, 6> e{};
    for (int a = 0; a < 3; ++a) {
        e[std::size_t(a)] = origin_mm[a] + (box_lo[a] - 0.5) * spacing_mm[a];
        e[std::size_t(a) + 3] = origin_mm[a] + (box_hi[a] + 0.5) * spacing_mm[a];
    }
    return e;
}

double smooth_phantom_mu(std::array<int, 3> dims, std::array<double, 3> spacing_mm, std::array<double, 3> p_mm) {
    double u[3];
    for (int a = 0; a < 3; ++a) u[a] = p_mm[a] / (0.5 * dims[a] * spacing_mm[a]);
    double mu = 0.0;
    for (const Bump &b : bumps) {
        const double r2 = ((u[0] - b.cx) * (u[0] - b.cx) + (u[1] - b.cy) * (u[1] - b.cy) + (u[2] - b.cz) * (u[2] - b.cz)) /
                          (b.radius * b.radius);
        if (r2 < 1.0) {
            const double w = 1.0 - r2;
            mu += b.amplitude * w * w * w;
        }
    }
    return mu;
}

ct::Volume make_smooth_phantom(std::array<int, 3> dims, std::array<double, 3> spacing_mm) {
    detail::check_grid("make_smooth_phantom", dims, spacing_mm);
    ct::Volume vol;
    vol.dims = dims;
    vol.spacing_mm = spacing_mm;
    for (int a = 0; a < 3; ++a) vol.origin_mm[a] = -0.5 * double(dims[a] - 1) * spacing_mm[a];
    vol.kind = ct::VoxelKind::f32;
    vol.f32.resize(vol.voxel_count());
    std::size_t idx = 0;
    for (int k = 0; k < dims[2]; ++k)
        for (int j = 0; j < dims[1]; ++j)
            for (int i = 0; i < dims[0]; ++i)
                vol.f32[idx++] = float(smooth_phantom_mu(dims, spacing_mm,
                                                         {vol.origin_mm[0] + i * spacing_mm[0], vol.origin_mm[1] + j * spacing_mm[1],
                                                          vol.origin_mm[2] + k * spacing_mm[2]}));
    return vol;
}

}  // namespace drr::phantom
