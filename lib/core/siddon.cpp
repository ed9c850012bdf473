#include <cmath>
#include <cstdint>
#include <limits>

#include "raycast.hpp"

namespace drr {
namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

// The walk along one axis: which voxel the ray is in, where it crosses the next plane.
struct AxisWalk {
    int index = 0;            // voxel index along the axis
    int steps = 0;            // planes still to cross inside the clip box
    std::ptrdiff_t step = 0;  // voxel offset of one step (+-stride)
    double plane = 0;         // index of the next plane to cross
    double plane_step = 0;    // +-1
    double alpha0 = 0;        // alpha of plane 0
    double alpha_per_plane = 0;
    double next_alpha() const { return steps > 0 ? alpha0 + plane * alpha_per_plane : infinity; }
};

struct AxisSpan {
    double alpha_min, alpha_max;
};

// Intersects the ray with the clip box's slab of one axis. Returns false when the ray runs
// parallel to the axis and outside the slab.
bool axis_span(const VoxelGrid &grid, const IndexBox &clip, int a, double p0, double d, AxisWalk *walk,
               AxisSpan *span) {
    const double plane0 = grid.origin_mm[a] - 0.5 * grid.spacing_mm[a];
    if (d == 0.0) {
        const double c = (p0 - plane0) / grid.spacing_mm[a];
        if (!(c >= double(clip.lo[a]) && c < double(clip.hi[a] + 1))) return false;
        walk->index = int(std::floor(c));
        if (walk->index > clip.hi[a]) walk->index = clip.hi[a];
        *span = {-infinity, infinity};
        return true;
    }
    const double inverse = 1.0 / d;
    walk->alpha0 = (plane0 - p0) * inverse;
    walk->alpha_per_plane = grid.spacing_mm[a] * inverse;
    const double at_lo = walk->alpha0 + double(clip.lo[a]) * walk->alpha_per_plane;
    const double at_hi = walk->alpha0 + double(clip.hi[a] + 1) * walk->alpha_per_plane;
    *span = d > 0.0 ? AxisSpan{at_lo, at_hi} : AxisSpan{at_hi, at_lo};
    return true;
}

int clamp_index(double value, int lo, int hi) {
    if (!(value > double(lo))) return lo;
    if (!(value < double(hi))) return hi;
    return int(value);
}

// Places the walk of one axis at alpha_in: voxel i is the one whose entry plane is crossed at or
// before alpha_in and whose exit plane after it (the same voxel a walk from further out reaches).
void start_axis(const VoxelGrid &grid, const IndexBox &clip, int a, double p0, double d, double alpha_in,
                double alpha_out, AxisWalk *walk) {
    walk->step = 0;
    walk->steps = 0;
    if (d == 0.0) return;
    const double plane0 = grid.origin_mm[a] - 0.5 * grid.spacing_mm[a];
    const double c_in = (p0 + alpha_in * d - plane0) / grid.spacing_mm[a];
    const double c_out = (p0 + alpha_out * d - plane0) / grid.spacing_mm[a];
    const int lo = clip.lo[a];
    const int hi = clip.hi[a];
    const auto alpha_at = [walk](int plane) { return walk->alpha0 + double(plane) * walk->alpha_per_plane; };
    int first;
    int last;
    if (d > 0.0) {
        first = clamp_index(std::floor(c_in), lo, hi);
        if (first > lo && alpha_at(first) > alpha_in) --first;
        if (first < hi && alpha_at(first + 1) <= alpha_in) ++first;
        last = clamp_index(std::ceil(c_out) - 1.0, lo, hi);
        walk->plane = double(first + 1);
        walk->plane_step = 1.0;
        walk->step = grid.stride[a];
        walk->steps = last > first ? last - first : 0;
    } else {
        first = clamp_index(std::ceil(c_in) - 1.0, lo, hi);
        if (first < hi && alpha_at(first + 1) > alpha_in) ++first;
        if (first > lo && alpha_at(first) <= alpha_in) --first;
        last = clamp_index(std::floor(c_out), lo, hi);
        walk->plane = double(first);
        walk->plane_step = -1.0;
        walk->step = -grid.stride[a];
        walk->steps = first > last ? first - last : 0;
    }
    walk->index = first;
}

template <typename Voxel, typename Value>
double walk(const Voxel *voxels, std::ptrdiff_t offset, AxisWalk x, AxisWalk y, AxisWalk z, double alpha_in,
            double alpha_out, Value value) {
    double ax = x.next_alpha();
    double ay = y.next_alpha();
    double az = z.next_alpha();
    double alpha = alpha_in;
    double sum = 0.0;
    // Exactly one plane crossing per iteration: the loop count is known before it starts.
    for (int crossings = x.steps + y.steps + z.steps; crossings > 0; --crossings) {
        const double value_here = value(voxels[offset]);
        if (ax <= ay && ax <= az) {
            sum += (ax - alpha) * value_here;
            alpha = ax;
            offset += x.step;
            x.plane += x.plane_step;
            --x.steps;
            ax = x.next_alpha();
        } else if (ay <= az) {
            sum += (ay - alpha) * value_here;
            alpha = ay;
            offset += y.step;
            y.plane += y.plane_step;
            --y.steps;
            ay = y.next_alpha();
        } else {
            sum += (az - alpha) * value_here;
            alpha = az;
            offset += z.step;
            z.plane += z.plane_step;
            --z.steps;
            az = z.next_alpha();
        }
    }
    sum += (alpha_out - alpha) * value(voxels[offset]);
    return sum;
}

}  // namespace

double siddon_line_integral(const VoxelGrid &grid, const IndexBox &clip, const double source[3],
                            const double target[3]) {
    if (clip.empty()) return 0.0;
    const double d[3] = {target[0] - source[0], target[1] - source[1], target[2] - source[2]};
    AxisWalk walks[3];
    double alpha_in = 0.0;
    double alpha_out = 1.0;
    for (int a = 0; a < 3; ++a) {
        AxisSpan span;
        if (!axis_span(grid, clip, a, source[a], d[a], &walks[a], &span)) return 0.0;
        alpha_in = std::fmax(alpha_in, span.alpha_min);
        alpha_out = std::fmin(alpha_out, span.alpha_max);
    }
    if (!(alpha_in < alpha_out)) return 0.0;
    for (int a = 0; a < 3; ++a) start_axis(grid, clip, a, source[a], d[a], alpha_in, alpha_out, &walks[a]);

    const std::ptrdiff_t offset =
        walks[0].index * grid.stride[0] + walks[1].index * grid.stride[1] + walks[2].index * grid.stride[2];
    const double length = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double sum;
    if (grid.voxel_type == VoxelType::i16_hu)
        sum = walk(static_cast<const std::int16_t *>(grid.voxels), offset, walks[0], walks[1], walks[2], alpha_in,
                   alpha_out, [](std::int16_t hu) { return double(hu_kernel_value(hu)); });
    else
        sum = walk(static_cast<const float *>(grid.voxels), offset, walks[0], walks[1], walks[2], alpha_in,
                   alpha_out, [](float mu) { return double(mu); });
    return sum * length * grid.mu_per_value;
}

}  // namespace drr
