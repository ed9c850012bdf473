// SPDX-License-Identifier: Apache-2.0
#pragma once
// What the validation phantoms (blocks, detail, metal) share about their grid: its checks, its
// centred origin, the int16 clamp, and which voxels an axis-aligned box in mm holds. Internal to
// the phantom library.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace drr::phantom::detail {

// Throws std::invalid_argument naming `fn` if a dimension is < 1, a spacing is not finite and
// > 0, or the voxel count exceeds 2^30 (the limits make_torso has).
inline void check_grid(const char *fn, const std::array<int, 3> &dims, const std::array<double, 3> &spacing_mm) {
    static const char *const axis = "xyz";
    double count = 1.0;
    for (int a = 0; a < 3; ++a) {
        if (dims[a] < 1)
            throw std::invalid_argument(std::string(fn) + ": dims along " + axis[a] + " must be >= 1, got " +
                                        std::to_string(dims[a]));
        if (!std::isfinite(spacing_mm[a]) || spacing_mm[a] <= 0.0)
            throw std::invalid_argument(std::string(fn) + ": spacing along " + axis[a] +
                                        " must be finite and > 0 mm, got " + std::to_string(spacing_mm[a]));
        count *= dims[a];
    }
    if (count > double(1u << 30)) throw std::invalid_argument(std::string(fn) + ": more than 2^30 voxels requested");
}

// The origin that centres the volume on (0, 0, 0), as make_torso has it.
inline std::array<double, 3> centred_origin(const std::array<int, 3> &dims, const std::array<double, 3> &spacing_mm) {
    std::array<double, 3> o{};
    for (int a = 0; a < 3; ++a) o[a] = -0.5 * double(dims[a] - 1) * spacing_mm[a];
    return o;
}

// HU rounded to the nearest integer and clamped to what int16 holds: a scanner's own clip, which
// steel (well above +32767 HU) runs into.
inline std::int16_t clamp_hu(double hu) {
    const double c = std::clamp(hu, -32768.0, 32767.0);
    return std::int16_t(std::lround(c));
}

// An axis-aligned box [lo, hi) in mm in the CT frame. A voxel belongs to it iff its centre lies
// inside, so the filled voxels' faces are the voxel boundaries nearest to lo and hi (exactly lo
// and hi when those are boundaries), and a box t * spacing thick holds exactly t voxel layers.
struct MmBox {
    std::array<double, 3> lo, hi;
};

// The voxel index range [first, last) of `box` along each axis, clamped to the volume.
struct IndexRange {
    std::array<int, 3> first, last;
};
inline IndexRange voxels_of(const MmBox &box, const std::array<int, 3> &dims, const std::array<double, 3> &spacing_mm,
                            const std::array<double, 3> &origin_mm) {
    IndexRange r{};
    for (int a = 0; a < 3; ++a) {
        // Centre i lies in [lo, hi) iff (lo - o) / s <= i < (hi - o) / s.
        const double f = std::ceil((box.lo[a] - origin_mm[a]) / spacing_mm[a]);
        const double l = std::ceil((box.hi[a] - origin_mm[a]) / spacing_mm[a]);
        r.first[a] = int(std::clamp(f, 0.0, double(dims[a])));
        r.last[a] = int(std::clamp(l, 0.0, double(dims[a])));
        if (r.last[a] < r.first[a]) r.last[a] = r.first[a];
    }
    return r;
}

}  // namespace drr::phantom::detail
