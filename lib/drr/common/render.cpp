// SPDX-License-Identifier: Apache-2.0
#include "drr/common/render.hpp"

#include <algorithm>
#include <cstdint>

#include <omp.h>

#include "drr/common/features.hpp"
#include "drr/siddon/siddon_packet.hpp"
#include "drr/trilinear/trilinear_packet.hpp"

namespace drr {
namespace {

// What every tile of one image shares, set up once per image.
struct ImagePlan {
    const RenderJob *job;
    RayFan fan;                    // the job's rays, in the grid frame for the ray casters
    TrilinearFan trilinear;        // for Method::trilinear
    SiddonPacketRead siddon_read;  // for Method::siddon: none, one ray at a time
};

void render_tile(const ImagePlan &plan, int tile, int tiles_across, float *image) {
    const RayFan &fan = plan.fan;
    const int a0 = (tile % tiles_across) * tile_side;
    const int b0 = (tile / tiles_across) * tile_side;
    const int a1 = std::min(a0 + tile_side, fan.cols);
    const int b1 = std::min(b0 + tile_side, fan.rows);
    for (int b = b0; b < b1; ++b) {
        float *row = image + std::size_t(b) * std::size_t(fan.cols);
        // Only the methods of this build (features.hpp); the context refuses the others.
        if (plan.job->method == Method::lightfield) {
            if constexpr (with_lightfield) lightfield_row(*plan.job->slab, plan.job->lightfield, b, a0, a1, row);
        } else if (plan.job->method == Method::trilinear) {
            if constexpr (with_trilinear) trilinear_image_row(plan.trilinear, fan, b, a0, a1, row);
        } else {
            if constexpr (with_siddon)
                siddon_image_row(*plan.job->grid, plan.job->clip, fan, plan.siddon_read, b, a0, a1, row);
        }
        if (plan.job->output != nullptr) apply_view_output(*plan.job->output, row, a0, a1);
    }
}

}  // namespace

void render_image(const RenderJob &job, int threads, float *image) {
    const int tiles_across = (job.fan.cols + tile_side - 1) / tile_side;
    const int tiles_down = (job.fan.rows + tile_side - 1) / tile_side;
    const int tiles = tiles_across * tiles_down;
    // A light field reads its slab, planned from the CT-frame fan; ray casters walk the grid.
    ImagePlan plan{&job, job.method == Method::lightfield ? job.fan : fan_in_grid(job.fan, *job.grid), TrilinearFan{},
                   SiddonPacketRead::none};
    if constexpr (with_trilinear) {
        if (job.method == Method::trilinear) {
            const double source[3] = {plan.fan.source.x(), plan.fan.source.y(), plan.fan.source.z()};
            plan.trilinear = prepare_trilinear_fan(*job.grid, job.clip, job.trilinear_step_mm, source);
        }
    }
    if constexpr (with_siddon) {
        if (job.method == Method::siddon) plan.siddon_read = siddon_packet_read(*job.grid, job.clip);
    }
    if (threads <= 1) {
        for (int tile = 0; tile < tiles; ++tile) render_tile(plan, tile, tiles_across, image);
        return;
    }
    // OpenMP's static schedule with chunk 1, written out: thread t takes tiles t, t + team, ...
    // libomp (LLVM 14) allocates inside its worksharing-loop entry on every loop; a plain
    // parallel region allocates nothing once the team is warm.
#pragma omp parallel num_threads(threads)
    {
        const int team = omp_get_num_threads();
        for (int tile = omp_get_thread_num(); tile < tiles; tile += team) render_tile(plan, tile, tiles_across, image);
    }
}

}  // namespace drr
