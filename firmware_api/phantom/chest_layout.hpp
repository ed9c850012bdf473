// SPDX-License-Identifier: Apache-2.0
#pragma once
// The shared dimensions of the synthetic chest, in mm in the CT frame: x = patient left (+) /
// right (-), y = superior (+, toward the head) / inferior (-), z = anterior (+) / posterior (-),
// the body centred on the origin. The skeleton and the soft-tissue model both read these, so that
// ribs hug the lungs and the lungs sit on the diaphragm. Internal to the phantom library.
#include <algorithm>
#include <cmath>

#include "phantom/vec3.hpp"

namespace drr::phantom::detail::layout {

// Body: an elliptic cylinder along y, skin and subcutaneous fat as concentric inner ellipses.
constexpr double body_a = 150.0;   // lateral semi-axis
constexpr double body_b = 105.0;   // AP semi-axis
constexpr double body_y_lo = -200.0;
constexpr double body_y_hi = 200.0;
constexpr double skin = 2.0;
constexpr double fat = 12.0;

// Thoracic cavity: an elliptic cross-section (centre z = cavity_zc) that is constant below
// cavity_taper_y and closes like a dome at cavity_apex_y (the lung apices).
constexpr double cavity_zc = -3.0;
constexpr double cavity_a = 120.0;
constexpr double cavity_b = 75.0;
constexpr double cavity_taper_y = 0.0;
constexpr double cavity_apex_y = 175.0;

// Cavity semi-axes at height y, as a fraction of (cavity_a, cavity_b); 0 above the apex.
inline double cavity_scale(double y) {
    if (y <= cavity_taper_y) return 1.0;
    if (y >= cavity_apex_y) return 0.0;
    const double u = (y - cavity_taper_y) / (cavity_apex_y - cavity_taper_y);
    return std::sqrt(1.0 - u * u);
}

// Whether (x, z) lies inside the cavity cross-section at height y, grown by `grow` mm.
inline bool in_cavity(Vec3 p, double grow = 0.0) {
    const double s = cavity_scale(p.y);
    if (s <= 0.0 && grow <= 0.0) return false;
    return sq(p.x / (cavity_a * s + grow)) + sq((p.z - cavity_zc) / (cavity_b * s + grow)) <= 1.0;
}

// Diaphragm: two paraboloid domes, the right one (x < 0, over the liver) 15 mm higher. The
// lungs are above dome_y, the abdomen below. The drop from each apex is capped, which makes the
// deep posterior and lateral costophrenic recesses.
struct Dome {
    double apex_y, x, z;
};
constexpr Dome dome_right{-50.0, -55.0, 5.0};
constexpr Dome dome_left{-65.0, 55.0, 0.0};
constexpr double dome_ax = 85.0;     // lateral curvature scale
constexpr double dome_az = 80.0;     // AP curvature scale
constexpr double dome_depth = 110.0; // drop at one scale length from the apex
constexpr double dome_max_drop = 100.0;
constexpr double diaphragm_thickness = 4.0;

inline double dome_one(const Dome &d, double x, double z) {
    const double drop = dome_depth * (sq((x - d.x) / dome_ax) + sq((z - d.z) / dome_az));
    return d.apex_y - std::min(drop, dome_max_drop);
}
inline double dome_y(double x, double z) { return std::max(dome_one(dome_right, x, z), dome_one(dome_left, x, z)); }

// Spine: one vertebra every vertebra_pitch along y, centred on x = 0.
constexpr double vertebra_pitch = 26.0;
constexpr double vertebra_y0 = 165.0;      // centre of the first thoracic vertebra (rib 1 level)
constexpr double vertebra_z = -35.0;       // centre of the vertebral bodies
// Vertebral bodies grow toward the lumbar spine.
inline double vertebra_semi_x(double y) { return 21.0 - 0.015 * y; }
inline double vertebra_semi_z(double y) { return 0.78 * vertebra_semi_x(y); }
inline double canal_z(double y) { return vertebra_z - vertebra_semi_z(y) - 8.0; }

// Ribs: rib n (1..12) leaves the spine at y = vertebra_y0 - (n-1)*pitch and runs on the cage,
// the cavity grown by rib_cage_gap, falling by rib_drop toward the front.
constexpr int rib_count = 12;
constexpr double rib_cage_gap = 9.0;
constexpr double rib_drop = 90.0;
constexpr double rib_start_x = 28.0;  // lateral distance of the rib angle from the midline

}  // namespace drr::phantom::detail::layout
