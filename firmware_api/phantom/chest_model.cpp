// SPDX-License-Identifier: Apache-2.0
#include "phantom/chest_model.hpp"

#include <algorithm>
#include <cmath>

#include "phantom/chest_layout.hpp"
#include "phantom/vessel_tree.hpp"

namespace drr::phantom::detail {

namespace L = layout;

namespace {

// Heart: an ellipsoid left of the midline, its long axis turned 35 degrees toward the apex
// (left and down), its lower part cut off by the left dome it sits on.
constexpr double heart_cx = 22.0, heart_cy = -35.0, heart_cz = 22.0;
constexpr double heart_a = 64.0, heart_b = 48.0, heart_c = 45.0;
constexpr double heart_cos = 0.819152044288992, heart_sin = -0.573576436351046;  // -35 degrees

bool in_heart(Vec3 p) {
    const double dx = p.x - heart_cx, dy = p.y - heart_cy;
    const double u = dx * heart_cos + dy * heart_sin;
    const double v = -dx * heart_sin + dy * heart_cos;
    return sq(u / heart_a) + sq(v / heart_b) + sq((p.z - heart_cz) / heart_c) <= 1.0;
}

// Lung parenchyma: denser toward the back (supine patient, gravity) and a smooth, deterministic
// texture of incommensurate waves; at most +-45 HU about -850 in total.
double lung_hu(Vec3 p) {
    const double g = std::clamp(-(p.z - L::cavity_zc) / L::cavity_b, -1.0, 1.0);
    const double t = 12.0 * std::sin(0.19 * p.x + 0.07 * p.y + 1.3) * std::sin(0.15 * p.y - 0.11 * p.z + 0.4) +
                     8.0 * std::sin(0.31 * p.x - 0.23 * p.y + 0.27 * p.z);
    return tissue_hu(Tissue::lung) + 25.0 * g + t;
}

bool in_ellipsoid(Vec3 p, Vec3 c, Vec3 semi) {
    return sq((p.x - c.x) / semi.x) + sq((p.y - c.y) / semi.y) + sq((p.z - c.z) / semi.z) <= 1.0;
}

}  // namespace

ChestModel::ChestModel() {
    // Trachea from the neck to the carina, then the main and lobar bronchi.
    const Vec3 carina{0, 60, 3}, rmb{-30, 40, -1}, lmb{38, 42, -4};
    airways_ = {
        make_tube({0, 205, 16}, carina, 9.0, 9.0),
        make_tube(carina, rmb, 7.0, 6.0),
        make_tube(rmb, {-42, 20, -3}, 5.5, 4.5),
        make_tube(rmb, {-50, 52, -2}, 4.5, 3.5),
        make_tube(carina, lmb, 6.0, 5.5),
        make_tube(lmb, {50, 20, -8}, 4.5, 4.0),
        make_tube(lmb, {52, 55, 0}, 4.0, 3.5),
    };
    // Aorta (ascending, arch making the aortic knob, descending beside the spine) and the
    // superior vena cava, which shape the mediastinal borders.
    great_vessels_ = {
        make_tube({8, 0, 30}, {8, 70, 22}, 15.0, 15.0),
        make_tube({8, 70, 22}, {20, 88, 5}, 14.0, 14.0),
        make_tube({20, 88, 5}, {30, 82, -18}, 14.0, 13.0),
        make_tube({30, 82, -18}, {27, 40, -22}, 13.0, 12.0),
        make_tube({27, 40, -22}, {22, -205, -22}, 12.0, 11.0),
        make_tube({-28, 150, 5}, {-26, 40, 12}, 11.0, 11.0),
    };

    // Pulmonary arteries: a trunk to each hilum, then a tree fanning out into each lung.
    const Vec3 trunk{8, 40, 12}, hilum_r{-45, 18, -2}, hilum_l{48, 30, -6};
    vessels_ = {make_tube(trunk, hilum_r, 8.0, 6.5), make_tube(trunk, hilum_l, 8.0, 6.5)};
    const auto inside = [this](Vec3 p) { return in_lung_space(p); };
    // Seven first-generation branches per lung: apical, anterior, lateral, posterior, and three
    // to the base, which holds most of the lung volume.
    TreeSpec right{hilum_r,
                   {{-0.35, 0.93, 0.05}, {-0.4, 0.5, 0.75}, {-0.9, 0.15, 0.35}, {-0.9, -0.1, -0.4},
                    {-0.45, -0.85, 0.15}, {-0.4, -0.7, -0.6}, {-0.75, -0.55, -0.1}},
                   36.0, 5.5, 6, 0x5249474854ull};
    TreeSpec left{hilum_l,
                  {{0.3, 0.94, 0.05}, {0.4, 0.5, 0.75}, {0.9, 0.2, 0.3}, {0.9, -0.05, -0.45},
                   {0.45, -0.85, 0.1}, {0.4, -0.7, -0.6}, {0.75, -0.55, -0.1}},
                  34.0, 5.3, 6, 0x4C454654ull};
    for (const TreeSpec *spec : {&right, &left})
        for (const Tube &t : grow_vessel_tree(*spec, inside)) vessels_.push_back(t);
}

void ChestModel::vessels_near_row(double y, double z, double margin, std::vector<std::uint16_t> &ids) const {
    ids.clear();
    for (std::size_t i = 0; i < vessels_.size(); ++i)
        if (tube_near_row(vessels_[i], y, z, margin)) ids.push_back(std::uint16_t(i));
}

bool ChestModel::in_mediastinum(Vec3 p) const {
    // A central band, widening toward the back for the spine and paravertebral muscles (a ramp,
    // not a step, so the medial lung borders do not show a double edge in an AP view).
    const double half = 20.0 + 13.0 * std::clamp((-35.0 - p.z) / 25.0, 0.0, 1.0);
    if (std::fabs(p.x - 3.0) < half) return true;
    if (in_heart(p)) return true;
    for (const Tube &t : great_vessels_)
        if (tube_depth(t, p) >= 0.0) return true;
    return false;
}

bool ChestModel::in_lung_space(Vec3 p) const {
    return p.y > L::dome_y(p.x, p.z) && L::in_cavity(p) && !in_mediastinum(p);
}

Sample ChestModel::at(Vec3 p, const std::vector<std::uint16_t> &vessel_ids) const {
    const auto sample = [](Tissue t) { return Sample{t, tissue_hu(t)}; };
    if (p.y < L::body_y_lo || p.y > L::body_y_hi) return sample(Tissue::outside_air);
    if (sq(p.x / L::body_a) + sq(p.z / L::body_b) > 1.0) return sample(Tissue::outside_air);

    Tissue bone;
    if (skeleton_.at(p, bone)) return sample(bone);
    for (const Tube &t : airways_)
        if (tube_depth(t, p) >= 0.0) return sample(Tissue::internal_air);

    const double a_in = L::body_a - L::skin, b_in = L::body_b - L::skin;
    if (sq(p.x / a_in) + sq(p.z / b_in) > 1.0) return sample(Tissue::skin);
    if (sq(p.x / (a_in - L::fat)) + sq(p.z / (b_in - L::fat)) > 1.0) return sample(Tissue::fat);

    const double dome = L::dome_y(p.x, p.z);
    if (p.y <= dome) return abdomen_at(p, dome);
    // Thorax: chest wall muscle outside the cavity, mediastinum, else lung with its vessels.
    if (!L::in_cavity(p) || in_mediastinum(p)) return sample(Tissue::soft);
    for (std::uint16_t id : vessel_ids)
        if (tube_depth(vessels_[id], p) >= 0.0) return sample(Tissue::vessel);
    return {Tissue::lung, lung_hu(p)};
}

Sample ChestModel::abdomen_at(Vec3 p, double dome) const {
    const auto sample = [](Tissue t) { return Sample{t, tissue_hu(t)}; };
    // The diaphragm muscle, and the abdominal wall outside the cavity outline.
    if (p.y > dome - L::diaphragm_thickness || !L::in_cavity(p)) return sample(Tissue::soft);
    // Gastric gas bubble under the left dome: the upper part of an ellipsoid, flat fluid level.
    if (p.y > -92.0 && in_ellipsoid(p, {62, -90, 22}, {30, 13, 24})) return sample(Tissue::internal_air);
    // Liver fills the right upper abdomen, its left lobe reaching across the midline in front.
    const double liver_x_max = 15.0 + 0.5 * std::max(0.0, p.z);
    if (p.x < liver_x_max && p.y > -185.0 + 0.5 * (p.x + 120.0)) return sample(Tissue::liver);
    if (in_ellipsoid(p, {85, -105, -40}, {25, 45, 35})) return sample(Tissue::spleen);
    return sample(Tissue::soft);
}

}  // namespace drr::phantom::detail
