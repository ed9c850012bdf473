// SPDX-License-Identifier: Apache-2.0
#include "phantom/metal.hpp"

#include "phantom/inserts.hpp"
#include "phantom/torso.hpp"

namespace drr::phantom {

namespace {

constexpr double titanium_hu = 7500.0;
constexpr double steel_hu = 40000.0;

std::vector<MetalInsert> build_inserts() {
    std::vector<MetalInsert> inserts;
    // Odd mm (25, -77, -61, 41, 31) are voxel centres of the default 2 mm grid, so the default
    // phantom holds voxels entirely inside each rod and the marker (the marker's centre voxel
    // then reads exactly +32767).
    for (double side : {-1.0, 1.0}) inserts.push_back({"rod", {side * 25, -30, -77}, {side * 25, 100, -77}, 3.0, titanium_hu});
    for (double y : {87.0, 61.0, 35.0, 9.0, -17.0})
        for (double side : {-1.0, 1.0}) inserts.push_back({"screw", {side * 24, y, -77}, {side * 9, y, -33}, 2.5, titanium_hu});
    inserts.push_back({"marker", {-61, 41, 31}, {-61, 41, 31}, 3.0, steel_hu});
    return inserts;
}

}  // namespace

const std::vector<MetalInsert> &metal_inserts() {
    static const std::vector<MetalInsert> inserts = build_inserts();
    return inserts;
}

ct::Volume make_metal_phantom(std::array<int, 3> dims, std::array<double, 3> spacing_mm) {
    ct::Volume vol = make_torso(dims, spacing_mm);
    for (const MetalInsert &m : metal_inserts()) {
        const detail::Vec3 a{m.a_mm[0], m.a_mm[1], m.a_mm[2]}, b{m.b_mm[0], m.b_mm[1], m.b_mm[2]};
        detail::paint_tube(vol, detail::make_tube(a, b, m.radius_mm, m.radius_mm), m.hu);
    }
    return vol;
}

}  // namespace drr::phantom
