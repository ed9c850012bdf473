#include "render.hpp"

#include <algorithm>
#include <cstdint>

#include <omp.h>

#include "siddon_packet.hpp"
#include "trilinear_packet.hpp"

namespace drr {
namespace {

// What every tile of one image shares, set up once per image.
struct ImagePlan {
    const RenderJob *job;
    double source[3];
    TrilinearFan trilinear;       // for Method::trilinear
    SiddonPacketRead siddon_read;  // for Method::siddon: none, one ray at a time
};

void target_of(const RayFan &fan, int a, int b, double target[3]) {
    const Vec3 p = fan.pixel(a, b);
    target[0] = p.x();
    target[1] = p.y();
    target[2] = p.z();
}

// Pixels a0..a1-1 of image row b, each its own Siddon walk.
void siddon_row(const ImagePlan &plan, int b, int a0, int a1, float *row) {
    for (int a = a0; a < a1; ++a) {
        double target[3];
        target_of(plan.job->fan, a, b, target);
        row[a] = float(siddon_line_integral(*plan.job->grid, plan.job->clip, plan.source, target));
    }
}

// The same pixels as packets of Siddon walks in lockstep; rays that miss stay out of the packet.
void siddon_packet_row(const ImagePlan &plan, int b, int a0, int a1, float *row) {
    const VoxelGrid &grid = *plan.job->grid;
    for (int a = a0; a < a1; a += siddon_packet_rays) {
        const int count = std::min(siddon_packet_rays, a1 - a);
        SiddonWalk walks[siddon_packet_rays];
        int pixel[siddon_packet_rays];
        int hits = 0;
        for (int r = 0; r < count; ++r) {
            double target[3];
            target_of(plan.job->fan, a + r, b, target);
            row[a + r] = 0.0f;
            if (plan_siddon_walk(grid, plan.job->clip, plan.source, target, &walks[hits])) pixel[hits++] = a + r;
        }
        if (hits == 0) continue;
        std::int64_t sums[siddon_packet_rays];
        siddon_hu_packet_sums(static_cast<const std::int16_t *>(grid.voxels), plan.siddon_read, walks, hits, sums);
        for (int h = 0; h < hits; ++h) row[pixel[h]] = float(siddon_integral_from_sum(grid, walks[h], double(sums[h])));
    }
}

// The same pixels as packets of trilinear rays.
void trilinear_row(const ImagePlan &plan, int b, int a0, int a1, float *row) {
    const RayFan &fan = plan.job->fan;
    for (int a = a0; a < a1; a += trilinear_packet_rays) {
        const int count = std::min(trilinear_packet_rays, a1 - a);
        double targets[trilinear_packet_rays][3];
        double integrals[trilinear_packet_rays];
        for (int r = 0; r < count; ++r)
            for (int i = 0; i < 3; ++i)  // fan.pixel(a + r, b), as Eigen evaluates it
                targets[r][i] = fan.first_pixel[i] + double(a + r) * fan.col_step[i] + double(b) * fan.row_step[i];
        trilinear_line_integrals(plan.trilinear, targets, count, integrals);
        for (int r = 0; r < count; ++r) row[a + r] = float(integrals[r]);
    }
}

void render_tile(const ImagePlan &plan, int tile, int tiles_across, float *image) {
    const RayFan &fan = plan.job->fan;
    const int a0 = (tile % tiles_across) * tile_side;
    const int b0 = (tile / tiles_across) * tile_side;
    const int a1 = std::min(a0 + tile_side, fan.cols);
    const int b1 = std::min(b0 + tile_side, fan.rows);
    for (int b = b0; b < b1; ++b) {
        float *row = image + std::size_t(b) * std::size_t(fan.cols);
        if (plan.job->method == Method::lightfield)
            lightfield_row(*plan.job->slab, plan.job->lightfield, b, a0, a1, row);
        else if (plan.job->method == Method::trilinear)
            trilinear_row(plan, b, a0, a1, row);
        else if (plan.siddon_read != SiddonPacketRead::none)
            siddon_packet_row(plan, b, a0, a1, row);
        else
            siddon_row(plan, b, a0, a1, row);
    }
}

}  // namespace

void render_image(const RenderJob &job, int threads, float *image) {
    const int tiles_across = (job.fan.cols + tile_side - 1) / tile_side;
    const int tiles_down = (job.fan.rows + tile_side - 1) / tile_side;
    const int tiles = tiles_across * tiles_down;
    ImagePlan plan{&job, {job.fan.source.x(), job.fan.source.y(), job.fan.source.z()}, TrilinearFan{},
                   SiddonPacketRead::none};
    if (job.method == Method::trilinear)
        plan.trilinear = prepare_trilinear_fan(*job.grid, job.clip, job.trilinear_step_mm, plan.source);
    else if (job.method == Method::siddon)
        plan.siddon_read = siddon_packet_read(*job.grid, job.clip);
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
