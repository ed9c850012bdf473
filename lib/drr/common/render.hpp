// SPDX-License-Identifier: Apache-2.0
#pragma once
// One DRR: a ray per pixel, spread over the thread team in a fixed partition of the image.
#include "drr/common/geometry.hpp"
#include "drr/common/view_output.hpp"
#include "drr/lightfield/lightfield.hpp"

namespace drr {

struct RenderJob {
    const VoxelGrid *grid = nullptr;
    IndexBox clip;
    Method method = Method::siddon;
    double trilinear_step_mm = 1.0;
    const Slab *slab = nullptr;  // Method::lightfield: the slab and this image in it, planned
    LightfieldImage lightfield;  // by plan_lightfield_image() (which checks coverage)
    RayFan fan;                  // in the CT frame
    const ViewOutput *output = nullptr;  // applied to every pixel (a beam-hardening mapping, ...); nullptr: none
};

// Square tiles of the image, dealt round-robin to the threads (OpenMP static schedule, chunk 1):
// neighbouring rays of a tile share cache lines, and the dealing balances rays that miss.
inline constexpr int tile_side = 8;

// Writes fan.cols * fan.rows floats to `image`. Each pixel is computed by one thread alone,
// so the image is bitwise the same for any thread count. job.method must be one this build holds
// (features.hpp): the callers check it against the configuration, which holds no other.
void render_image(const RenderJob &job, int threads, float *image);

}  // namespace drr
