// SPDX-License-Identifier: Apache-2.0
#pragma once
// Tapered tubes with rounded ends: the building block of airways, vessels, clavicles and rib
// necks. Consecutive tubes that share an end point join without gaps. Internal to the phantom
// library.
#include <algorithm>

#include "phantom/vec3.hpp"

namespace drr::phantom::detail {

struct Tube {
    Vec3 a, b;               // axis end points, mm
    double ra = 0, rb = 0;   // radius at a and at b, mm
    Vec3 lo, hi;             // axis-aligned bounding box including the radius
    Vec3 ab;                 // b - a
    double inv_len2 = 0;     // 1 / |b - a|^2 (0 for a degenerate tube, which is then a sphere)
};

// A tube from a (radius ra) to b (radius rb); radii in mm, > 0.
inline Tube make_tube(Vec3 a, Vec3 b, double ra, double rb) {
    Tube t;
    t.a = a;
    t.b = b;
    t.ra = ra;
    t.rb = rb;
    t.ab = b - a;
    const double len2 = dot(t.ab, t.ab);
    t.inv_len2 = len2 > 0 ? 1.0 / len2 : 0.0;
    const double r = std::max(ra, rb);
    t.lo = {std::min(a.x, b.x) - r, std::min(a.y, b.y) - r, std::min(a.z, b.z) - r};
    t.hi = {std::max(a.x, b.x) + r, std::max(a.y, b.y) + r, std::max(a.z, b.z) + r};
    return t;
}

// How deep p lies inside the tube, in mm: the radius at the nearest axis point minus the distance
// to it. Zero or more means inside; any negative value means outside (points outside the bounding
// box return -1 without further work, which is why the value is not a distance there).
inline double tube_depth(const Tube &t, Vec3 p) {
    if (p.x < t.lo.x || p.x > t.hi.x || p.y < t.lo.y || p.y > t.hi.y || p.z < t.lo.z || p.z > t.hi.z) return -1.0;
    const double s = std::clamp(dot(p - t.a, t.ab) * t.inv_len2, 0.0, 1.0);
    const Vec3 c = t.a + t.ab * s;
    return t.ra + (t.rb - t.ra) * s - norm(p - c);
}

// Whether the tube's bounding box comes within `margin` of the line {y = y, z = z} (a voxel row
// along x): used to test only the few tubes a row can touch.
inline bool tube_near_row(const Tube &t, double y, double z, double margin) {
    return y >= t.lo.y - margin && y <= t.hi.y + margin && z >= t.lo.z - margin && z <= t.hi.z + margin;
}

}  // namespace drr::phantom::detail
