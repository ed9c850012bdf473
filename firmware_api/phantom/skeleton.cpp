// SPDX-License-Identifier: Apache-2.0
#include "phantom/skeleton.hpp"

#include <algorithm>
#include <cmath>

#include "phantom/chest_layout.hpp"

namespace drr::phantom::detail {

namespace L = layout;

namespace {

constexpr double pi = 3.14159265358979323846;

// Vertebra n has its centre at this y (n = 0 is the first thoracic vertebra).
double vertebra_y(int n) { return L::vertebra_y0 - n * L::vertebra_pitch; }

// Rib cross-section: flat, 9 mm thick (radially) and 14 mm high, with a 2 mm cortex.
constexpr double rib_half_radial = 4.5;
constexpr double rib_half_height = 7.0;
constexpr double rib_cortex = 2.0;

// Where along the cage (angle theta from the posterior midline, pi = sternum) rib n (1..12)
// turns into cartilage and where the cartilage ends. Ribs 11 and 12 float; 8-10 end at the costal
// margin instead of the sternum.
struct RibExtent {
    double bone_end, cartilage_end;
};
RibExtent rib_extent(int n, double cage_a) {
    const double to_sternum = pi - std::asin(std::min(1.0, 16.0 / cage_a));
    if (n <= 7) return {0.78 * pi, to_sternum};
    if (n <= 10) return {0.76 * pi, std::min(to_sternum, 0.90 * pi)};
    if (n == 11) return {0.58 * pi, 0.58 * pi};
    return {0.45 * pi, 0.45 * pi};
}

// Cage semi-axes at height y: the cavity grown by the rib gap.
double cage_a(double y) { return L::cavity_a * L::cavity_scale(y) + L::rib_cage_gap; }
double cage_b(double y) { return L::cavity_b * L::cavity_scale(y) + L::rib_cage_gap; }

}  // namespace

Skeleton::Skeleton() {
    // Vertebrae from above the body to below it, so every y in the body has its vertebra.
    first_vertebra_ = int(std::floor((L::vertebra_y0 - L::body_y_hi) / L::vertebra_pitch)) - 1;
    const int last = int(std::ceil((L::vertebra_y0 - L::body_y_lo) / L::vertebra_pitch)) + 1;
    for (int n = first_vertebra_; n <= last; ++n) {
        std::vector<Tube> tubes;
        const double y = vertebra_y(n);
        const double cz = L::canal_z(y);
        const bool has_rib = n >= 0 && n < L::rib_count;
        for (double side : {-1.0, 1.0}) {
            if (has_rib) {
                // Thoracic: the transverse process reaches back to the rib's angle, where the rib
                // starts on the cage; the rib neck joins that point to the vertebral body.
                const double ca = cage_a(y), cb = cage_b(y);
                const double th = std::asin(std::min(1.0, L::rib_start_x / ca));
                const Vec3 start{side * ca * std::sin(th), y, L::cavity_zc - cb * std::cos(th)};
                tubes.push_back(make_tube({side * 8.0, y, cz}, start + Vec3{0, 0, 3.0}, 4.5, 3.5));
                tubes.push_back(make_tube({side * (L::vertebra_semi_x(y) - 4.0), y, L::vertebra_z - 5.0}, start, 3.5, 3.5));
            } else {
                // Cervical and lumbar: plain transverse processes.
                tubes.push_back(make_tube({side * 8.0, y, cz}, {side * 32.0, y, cz - 8.0}, 4.0, 3.0));
            }
        }
        vertebra_tubes_.push_back(std::move(tubes));
    }
    // Clavicles: S-shaped, from the manubrium out and back to the shoulders.
    for (double s : {-1.0, 1.0}) {
        clavicles_.push_back(make_tube({s * 20, 140, 72}, {s * 60, 152, 70}, 6.5, 6.0));
        clavicles_.push_back(make_tube({s * 60, 152, 70}, {s * 100, 162, 53}, 6.0, 5.8));
        clavicles_.push_back(make_tube({s * 100, 162, 53}, {s * 127, 166, 27}, 5.8, 5.5));
    }
}

bool Skeleton::at(Vec3 p, Tissue &out) const {
    return spine_at(p, out) || rib_at(p, out) || sternum_at(p, out) || clavicle_at(p, out);
}

bool Skeleton::spine_at(Vec3 p, Tissue &out) const {
    if (std::fabs(p.x) > 45.0 || p.z > -5.0) return false;
    const int n = int(std::lround((L::vertebra_y0 - p.y) / L::vertebra_pitch));
    const double yv = vertebra_y(n);
    const double dy = p.y - yv;
    const double sx = L::vertebra_semi_x(p.y), sz = L::vertebra_semi_z(p.y);
    const double zb = p.z - L::vertebra_z;

    // Vertebral body (20 mm high) with a 1.5 mm shell, discs filling the 6 mm gaps.
    if (sq(p.x / sx) + sq(zb / sz) <= 1.0) {
        const double half = 0.5 * L::vertebra_pitch - 3.0;
        if (std::fabs(dy) <= half) {
            const bool shell = std::fabs(dy) > half - 1.5 || sq(p.x / (sx - 1.5)) + sq(zb / (sz - 1.5)) > 1.0;
            out = shell ? Tissue::spine_cortex : Tissue::cancellous;
        } else {
            out = Tissue::disc;
        }
        return true;
    }
    // Neural arch around the canal (radius 7.5 mm, 4 mm of bone), 16 mm high.
    const double cz = L::canal_z(p.y);
    const double r = std::hypot(p.x, p.z - cz);
    if (r >= 7.5 && r <= 11.5 && std::fabs(dy) <= 8.0) {
        out = Tissue::posterior_arch;
        return true;
    }
    // Spinous process: a plate sloping down toward its tip, as in the thoracic spine. The tip
    // reaches below the vertebra's own pitch, so the process of the vertebra above is tested too.
    const double z0 = cz - 10.0;
    if (p.z <= z0 && p.z >= cz - 30.0 && std::fabs(p.x) <= 3.5) {
        for (int m = n - 1; m <= n; ++m) {
            if (std::fabs(p.y - vertebra_y(m) + 0.8 * (z0 - p.z)) <= 5.0) {
                out = Tissue::posterior_arch;
                return true;
            }
        }
    }
    // Transverse processes and rib necks of this vertebra and its neighbours.
    for (int m = n - 1; m <= n + 1; ++m) {
        const int idx = m - first_vertebra_;
        if (idx < 0 || idx >= int(vertebra_tubes_.size())) continue;
        for (const Tube &t : vertebra_tubes_[std::size_t(idx)]) {
            if (tube_depth(t, p) >= 0.0) {
                out = Tissue::posterior_arch;
                return true;
            }
        }
    }
    return false;
}

bool Skeleton::rib_at(Vec3 p, Tissue &out) const {
    const double y_top = L::vertebra_y0 + rib_half_height + 2.0;
    const double y_bottom = vertebra_y(L::rib_count - 1) - L::rib_drop - rib_half_height - 2.0;
    if (p.y > y_top || p.y < y_bottom) return false;

    // Where p sits relative to the cage ellipse at its own height: radial offset d (mm, + outward,
    // first-order distance to the ellipse) and angle theta from the posterior midline.
    const double ca = cage_a(p.y), cb = cage_b(p.y);
    const double ax = std::fabs(p.x), zz = p.z - L::cavity_zc;
    const double rho = std::sqrt(sq(ax / ca) + sq(zz / cb));
    if (rho <= 0.0) return false;
    const double grad = std::sqrt(sq(ax / (ca * ca)) + sq(zz / (cb * cb))) / rho;
    const double d = (rho - 1.0) / grad;
    if (std::fabs(d) > rib_half_radial) return false;
    const double theta = std::atan2(ax / ca, -zz / cb);
    if (theta < std::asin(std::min(1.0, L::rib_start_x / ca))) return false;

    // Ribs fall by rib_drop from back to front along (1 - cos theta) / 2; pick the nearest one.
    const double fall = L::rib_drop * 0.5 * (1.0 - std::cos(theta));
    const long n = std::lround((L::vertebra_y0 - fall - p.y) / L::vertebra_pitch) + 1;
    if (n < 1 || n > L::rib_count) return false;
    const double dy = p.y - (vertebra_y(int(n) - 1) - fall);
    // Measure the height across the sloping rib, not vertically, so sloping parts stay 12 mm high.
    const double slope = L::rib_drop * 0.5 * std::sin(theta) /
                         std::sqrt(sq(ca * std::cos(theta)) + sq(cb * std::sin(theta)));
    const double h = dy / std::sqrt(1.0 + slope * slope);
    if (sq(d / rib_half_radial) + sq(h / rib_half_height) > 1.0) return false;

    const RibExtent ext = rib_extent(int(n), ca);
    if (theta > ext.cartilage_end) return false;
    if (theta > ext.bone_end) {
        out = Tissue::cartilage;
        return true;
    }
    const bool core = sq(d / (rib_half_radial - rib_cortex)) + sq(h / (rib_half_height - rib_cortex)) <= 1.0;
    out = core ? Tissue::marrow : Tissue::cortical;
    return true;
}

bool Skeleton::sternum_at(Vec3 p, Tissue &out) const {
    // Manubrium (wide, 105..138), body, xiphoid (-55..-35); leaning back a little toward the top.
    if (p.y < -55.0 || p.y > 138.0 || p.z < 55.0 || std::fabs(p.x) > 30.0) return false;
    const double zc = 78.0 - (p.y + 55.0) * (8.0 / 193.0);
    double half_w, half_t;
    if (p.y > 105.0) {
        half_w = 26.0 - (p.y - 105.0) * 0.2;
        half_t = 7.0;
    } else if (p.y > -35.0) {
        half_w = 15.0;
        half_t = 6.0;
    } else {
        half_w = 7.0;
        half_t = 3.0;
    }
    if (sq(p.x / half_w) + sq((p.z - zc) / half_t) > 1.0) return false;
    out = Tissue::sternum;
    return true;
}

bool Skeleton::clavicle_at(Vec3 p, Tissue &out) const {
    double depth = -1.0;
    for (const Tube &t : clavicles_) depth = std::max(depth, tube_depth(t, p));
    if (depth < 0.0) return false;
    out = depth < 1.5 ? Tissue::cortical : Tissue::marrow;
    return true;
}

}  // namespace drr::phantom::detail
