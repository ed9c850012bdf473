// SPDX-License-Identifier: Apache-2.0
#include "timing_scene.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "phantom/torso.hpp"

namespace drr::timing {
namespace {

// host_tools/scenes/default.json and host_tools/common/scene.cpp, default_scene().
constexpr int phantom_voxels = 256;
constexpr double phantom_spacing_mm = 2.0;
constexpr double sad_mm = 1000.0, sid_mm = 1500.0;
constexpr int scene_pixels = 512;
constexpr double field_mm = 400.0;
constexpr double rotation_deg = 5.0, translation_mm = 10.0;
constexpr double slab_focal_mm = 10.0, slab_image_mm = 0.75;
constexpr double gantry_deg[max_views] = {0.0, 90.0};

}  // namespace

void make_phantom(TimingScene &scene) {
    scene.ct = phantom::make_torso({phantom_voxels, phantom_voxels, phantom_voxels},
                                   {phantom_spacing_mm, phantom_spacing_mm, phantom_spacing_mm});
    drr_volume &v = scene.volume;
    std::memset(&v, 0, sizeof v);
    v.struct_size = sizeof v;
    for (int a = 0; a < 3; ++a) {
        v.dims[a] = scene.ct.dims[a];
        v.spacing_mm[a] = scene.ct.spacing_mm[a];
        v.origin_mm[a] = scene.ct.origin_mm[a];
    }
    v.voxel_type = DRR_VOXEL_I16_HU;
    v.voxels = scene.ct.data();  // mu of water and air threshold: the library's defaults, as the scene's
    const std::array<double, 3> centre = scene.ct.centre_mm();
    std::copy(centre.begin(), centre.end(), scene.isocenter_ct_mm);
}

void set_default_views(TimingScene &scene, int views, int cols, int rows) {
    const int side = std::max(cols, rows);
    const double pitch = field_mm / side;
    scene.views = views;
    for (int k = 0; k < views; ++k) {
        const drr_status s = drr_view_from_gantry(sad_mm, sid_mm, gantry_deg[k], cols, rows, pitch, &scene.view[k]);
        if (s != DRR_OK) throw std::runtime_error(std::string("drr_view_from_gantry: ") + drr_status_string(s));
    }
    for (int k = 0; k < 6; ++k) {
        const double half = k < 3 ? rotation_deg : translation_mm;
        scene.search.lo[k] = -half;
        scene.search.hi[k] = half;
    }
    const double binning = double(scene_pixels) / side;
    scene.focal_mm = slab_focal_mm * binning;
    scene.image_mm = slab_image_mm * binning;
    char text[200];
    std::snprintf(text, sizeof text, "%d x %d pixels of %.5g mm, SAD %g, SID %g, gantry %s, search +-%g deg +-%g mm",
                  cols, rows, pitch, sad_mm, sid_mm, views == 1 ? "0 (AP)" : "0 (AP) and 90 (lateral)", rotation_deg,
                  translation_mm);
    scene.description = text;
}

int scene_max_cols(const TimingScene &scene) {
    int cols = 1;
    for (int k = 0; k < scene.views; ++k) cols = std::max(cols, int(scene.view[k].cols));
    return cols;
}

int scene_max_rows(const TimingScene &scene) {
    int rows = 1;
    for (int k = 0; k < scene.views; ++k) rows = std::max(rows, int(scene.view[k].rows));
    return rows;
}

}  // namespace drr::timing
