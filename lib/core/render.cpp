#include "render.hpp"

#include <algorithm>

#include <omp.h>

#include "trilinear_packet.hpp"

namespace drr {
namespace {

void render_tile(const RenderJob &job, const TrilinearFan &trilinear, int tile, int tiles_across, float *image) {
    const RayFan &fan = job.fan;
    const int a0 = (tile % tiles_across) * tile_side;
    const int b0 = (tile / tiles_across) * tile_side;
    const int a1 = std::min(a0 + tile_side, fan.cols);
    const int b1 = std::min(b0 + tile_side, fan.rows);
    const double source[3] = {fan.source.x(), fan.source.y(), fan.source.z()};
    for (int b = b0; b < b1; ++b) {
        float *row = image + std::size_t(b) * std::size_t(fan.cols);
        if (job.method == Method::siddon) {
            for (int a = a0; a < a1; ++a) {
                const Vec3 p = fan.pixel(a, b);
                const double target[3] = {p.x(), p.y(), p.z()};
                row[a] = float(siddon_line_integral(*job.grid, job.clip, source, target));
            }
            continue;
        }
        // Trilinear: the pixels of a tile row form one packet of rays.
        for (int a = a0; a < a1; a += trilinear_packet_rays) {
            const int count = std::min(trilinear_packet_rays, a1 - a);
            double targets[trilinear_packet_rays][3];
            double integrals[trilinear_packet_rays];
            for (int r = 0; r < count; ++r)
                for (int i = 0; i < 3; ++i)  // fan.pixel(a + r, b), as Eigen evaluates it
                    targets[r][i] = fan.first_pixel[i] + double(a + r) * fan.col_step[i] + double(b) * fan.row_step[i];
            trilinear_line_integrals(trilinear, targets, count, integrals);
            for (int r = 0; r < count; ++r) row[a + r] = float(integrals[r]);
        }
    }
}

}  // namespace

void render_image(const RenderJob &job, int threads, float *image) {
    const int tiles_across = (job.fan.cols + tile_side - 1) / tile_side;
    const int tiles_down = (job.fan.rows + tile_side - 1) / tile_side;
    const int tiles = tiles_across * tiles_down;
    const double source[3] = {job.fan.source.x(), job.fan.source.y(), job.fan.source.z()};
    TrilinearFan trilinear;
    if (job.method == Method::trilinear)
        trilinear = prepare_trilinear_fan(*job.grid, job.clip, job.trilinear_step_mm, source);
    if (threads <= 1) {
        for (int tile = 0; tile < tiles; ++tile) render_tile(job, trilinear, tile, tiles_across, image);
        return;
    }
    // OpenMP's static schedule with chunk 1, written out: thread t takes tiles t, t + team, ...
    // libomp (LLVM 14) allocates inside its worksharing-loop entry on every loop; a plain
    // parallel region allocates nothing once the team is warm.
#pragma omp parallel num_threads(threads)
    {
        const int team = omp_get_num_threads();
        for (int tile = omp_get_thread_num(); tile < tiles; tile += team)
            render_tile(job, trilinear, tile, tiles_across, image);
    }
}

}  // namespace drr
