// SPDX-License-Identifier: Apache-2.0
#pragma once
// What a slab is worth on the scene's own CT: the light field from it against the exact (Siddon)
// DRR at poses across the search space, and where the largest errors lie. drr-slab measures
// every slab it builds and stores the figures in the slab's accuracy record (drr.h,
// drr_slab_accuracy).
#include <string>
#include <vector>

#include "common/session.hpp"
#include "drr/drr.h"

namespace drr::tools {

// `count` poses drawn uniformly from the search space, the same for every run with the same seed.
std::vector<drr_pose> random_poses(const drr_search_space &search, int count, unsigned seed);

// `count` poses of the search space, the same for the same seed: its centre, the centres of its
// 12 faces, then as many of its 64 corners as random interior poses (corners drawn without
// repeats, at most 64). With fewer than 13, the first `count` of centre and faces.
std::vector<drr_pose> accuracy_poses(const drr_search_space &search, int count, unsigned seed);

// Renders every pose with the light field (view `view`'s slab attached to the session) and with
// `reference` on the session's CT, and measures the light field's error (drr_slab_accuracy's
// fields; seed and targets as given). The session's view must output line integrals.
drr_slab_accuracy measure_slab_accuracy(Session &session, int view, const std::vector<drr_pose> &poses, unsigned seed,
                                        int32_t reference = DRR_METHOD_SIDDON);

// The same from images already rendered: light[p] and exact[p] of pose p, cols x rows each.
drr_slab_accuracy accuracy_of_images(const std::vector<std::vector<float>> &light,
                                     const std::vector<std::vector<float>> &exact, int cols, int rows, unsigned seed,
                                     int32_t reference = DRR_METHOD_SIDDON);

// Where the errors of one image against its reference lie (drr.h explains the classes): counts
// of the pixels in each class, of all and of the 1% largest absolute errors.
struct ErrorPlaces {
    double all[3] = {0, 0, 0};  // per PixelClass
    double top[3] = {0, 0, 0};
};
enum PixelClass { bone_edge = 0, skin_edge = 1, elsewhere = 2 };
// Classifies reference's pixels (cols x rows) with the gradient `edge_threshold` and adds the
// counts to *places.
void add_error_places(const std::vector<float> &image, const std::vector<float> &reference, int cols, int rows,
                      double edge_threshold, ErrorPlaces *places);
// The pixel classes of `reference`, one per pixel.
std::vector<PixelClass> classify_pixels(const std::vector<float> &reference, int cols, int rows, double edge_threshold);

// The record in a few lines, as drr-slab prints it after a build and --info shows it.
std::string describe_accuracy(const drr_slab_accuracy &a);

}  // namespace drr::tools
