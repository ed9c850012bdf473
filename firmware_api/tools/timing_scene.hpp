// SPDX-License-Identifier: Apache-2.0
#pragma once
// What drr-timing renders: the host tools' default scene (host_tools/scenes/default.json) written
// out in code, so that the target needs no file and no JSON: the default torso phantom at the
// isocentre, the AP view at gantry 0 (SAD 1000, SID 1500, a 400 mm detector), +-5 degrees and
// +-10 mm, the slab sampled 10 mm / 0.75 mm at 512^2 pixels. A second view is lateral (gantry 90).
#include <string>

#include "drr/drr.h"
#include "phantom/ct_volume.hpp"

namespace drr::timing {

inline constexpr int max_views = 2;

struct TimingScene {
    ct::Volume ct;  // the default phantom, int16 HU
    drr_volume volume{};
    double isocenter_ct_mm[3] = {0, 0, 0};
    int views = 0;
    drr_view view[max_views]{};
    drr_search_space search{};
    // The sampling of a slab built in memory: the default scene's, scaled by 512 / the larger
    // detector side, so that a binned detector gets a proportionally smaller slab.
    double focal_mm = 0.0, image_mm = 0.0;
    std::string description;
};

// Makes the default phantom (256^3 at 2 mm) and points scene.volume at it.
void make_phantom(TimingScene &scene);

// The default scene's geometry for `views` views of cols x rows pixels (pitch 400 mm / the larger
// side), its search space and the scaled slab sampling.
void set_default_views(TimingScene &scene, int views, int cols, int rows);

// The largest detector of the scene's views.
int scene_max_cols(const TimingScene &scene);
int scene_max_rows(const TimingScene &scene);

}  // namespace drr::timing
