// SPDX-License-Identifier: Apache-2.0
#pragma once
// Slab spacings chosen from a requested error (a scene's slab.target_psnr_db and/or
// slab.target_max_error), by measurement on the scene's own CT.
//
// How a sampling is judged without building its slab: a pilot. For each measured pose the pilot
// plans the slab of that pose alone (a search space of one point) at the sampling, builds it and
// renders the pose from it. The planner anchors every slab's lattice at the identity pose's rays
// and the source, whatever its search space, so this small slab holds the very samples the whole
// slab would hold around the pose: the pilot's image is the whole slab's image of that pose (to
// the rounding of the sample positions, and of a u16 scale taken from the small slab's largest
// sample). So the prediction is a measurement, not a model; a model fitted to pilot points would
// need no fewer renders to be trusted on a CT unlike the ones it was fitted on. Its cost is some
// 16 slices of one pose's rays per pose and sampling, about a tenth of a second per pose at
// 512^2 on this machine (r^2 times that with fitted samples), against seconds to minutes for a
// whole slab. With fitted samples (slab.fit_supersample) the claim is approximate: a fitted
// sample depends on its slice's extent through the least-squares solve, so the pilot's small
// slab differs from the whole slab's near the image's edge; drr-slab measures the built slab and
// exits 2 when it misses what the pilot predicted.
//
// The search: for each focal spacing of a fixed list, bisection over a fixed list of image
// spacings (coarse to fine) for the coarsest that meets the target, among those whose whole slab
// fits the byte limit (bytes come from planning alone); then the fewest bytes among those found.
// Bisection assumes the error falls as the image spacing does. The median nearly does; the
// worst pose not always (the validation set's blocks, lateral view: 40.2 dB at 1.2 mm, 36.2 at
// 1.0), so the slab chosen always meets the target, as measured, but a smaller one may exist,
// and "best reachable" is the best of those tried. The value type stays the scene's (u16 gives
// float32's error to three digits at half the bytes).
#include <cstdint>
#include <string>
#include <vector>

#include "common/progress.hpp"
#include "common/slab_build.hpp"
#include "drr/drr.h"

namespace drr::tools {

struct SlabTarget {
    double psnr_db = 0.0;        // median over the poses; 0: none
    double worst_psnr_db = 0.0;  // the worst pose's; 0: none
    double max_error = 0.0;      // largest absolute error over the poses; 0: none
};

// Whether figures meet every target set.
bool meets_target(const drr_slab_accuracy &a, const SlabTarget &target);

// The pilot of view `view` at fixed poses: Siddon's images rendered once, then any sampling.
class SlabPilot {
public:
    SlabPilot(SlabBuilder &builder, int view, std::vector<drr_pose> poses, unsigned seed);
    // What the whole slab of this sampling gives at the poses (drr_slab_accuracy's figures).
    drr_slab_accuracy measure(double focal_mm, double image_mm, int32_t value_type, Progress *progress = nullptr);
    std::size_t poses() const { return poses_.size(); }

private:
    SlabBuilder &builder_;
    int view_;
    std::vector<drr_pose> poses_;
    unsigned seed_;
    std::vector<std::vector<float>> exact_;
};

// One sampling the planner looked at.
struct SamplingTrial {
    double focal_mm = 0.0, image_mm = 0.0;
    std::uint64_t file_bytes = 0;   // the whole slab's, header included
    bool measured = false;          // false: over the byte limit, not piloted
    drr_slab_accuracy predicted{};  // when measured
    bool meets = false;
};

struct SamplingPlan {
    bool found = false;          // a trial meets the target within the bytes
    SamplingTrial chosen;        // found: the fewest bytes that meet it; else the best reachable
    std::vector<SamplingTrial> trials;
};

// Focal and image spacings tried (mm), coarse to fine.
const std::vector<double> &planner_focal_spacings();
const std::vector<double> &planner_image_spacings();

// Chooses view `view`'s spacings for `target` within `max_bytes` (file bytes), in the scene's
// value type. Not found: `chosen` is the measured trial closest to the target (the largest of
// its smallest margins, in dB, over the targets set), or, when no slab fits at all, the smallest
// one tried (not measured).
SamplingPlan plan_sampling(SlabBuilder &builder, int view, const SlabTarget &target, std::uint64_t max_bytes,
                           SlabPilot &pilot);

}  // namespace drr::tools
