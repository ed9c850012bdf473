#include "render.hpp"

#include <algorithm>

namespace drr {
namespace {

void render_tile(const RenderJob &job, int tile, int tiles_across, float *image) {
    const RayFan &fan = job.fan;
    const int a0 = (tile % tiles_across) * tile_side;
    const int b0 = (tile / tiles_across) * tile_side;
    const int a1 = std::min(a0 + tile_side, fan.cols);
    const int b1 = std::min(b0 + tile_side, fan.rows);
    const double source[3] = {fan.source.x(), fan.source.y(), fan.source.z()};
    for (int b = b0; b < b1; ++b) {
        for (int a = a0; a < a1; ++a) {
            const Vec3 p = fan.pixel(a, b);
            const double target[3] = {p.x(), p.y(), p.z()};
            const double integral =
                job.method == Method::siddon
                    ? siddon_line_integral(*job.grid, job.clip, source, target)
                    : trilinear_line_integral(*job.grid, job.clip, job.trilinear_step_mm, source, target);
            image[std::size_t(b) * std::size_t(fan.cols) + std::size_t(a)] = float(integral);
        }
    }
}

}  // namespace

void render_image(const RenderJob &job, int threads, float *image) {
    const int tiles_across = (job.fan.cols + tile_side - 1) / tile_side;
    const int tiles_down = (job.fan.rows + tile_side - 1) / tile_side;
    const int tiles = tiles_across * tiles_down;
    if (threads <= 1) {
        for (int tile = 0; tile < tiles; ++tile) render_tile(job, tile, tiles_across, image);
        return;
    }
#pragma omp parallel for schedule(static, 1) num_threads(threads)
    for (int tile = 0; tile < tiles; ++tile) render_tile(job, tile, tiles_across, image);
}

}  // namespace drr
