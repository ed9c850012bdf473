// SPDX-License-Identifier: Apache-2.0
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "drr/common/calibration.hpp"
#include "drr/trilinear/trilinear.hpp"
#include "drr/trilinear/trilinear_ray.hpp"

namespace drr {
namespace {

using namespace trilinear_detail;

// Lower stencil index and weight of the upper neighbour along one axis, clamped so that the
// field is constant between the outermost voxel centres and the volume faces.
struct Stencil {
    std::ptrdiff_t offset;
    std::ptrdiff_t step;
    double weight;
};

inline Stencil stencil(double c, int n, std::ptrdiff_t stride) {
    const double floor_c = std::floor(c);
    if (!(floor_c >= 0.0)) return {0, n > 1 ? stride : 0, 0.0};
    if (!(floor_c < double(n - 1))) return {std::ptrdiff_t(n - 1) * stride, 0, 0.0};
    return {std::ptrdiff_t(floor_c) * stride, stride, c - floor_c};
}

// Sample at continuous voxel coordinates c, clamped at the volume faces (slow path).
template <typename Voxel, typename Value>
float sample_clamped(const Voxel *voxels, const VoxelGrid &grid, const double c[3], Value value) {
    const Stencil sx = stencil(c[0], grid.dims[0], grid.stride[0]);
    const Stencil sy = stencil(c[1], grid.dims[1], grid.stride[1]);
    const Stencil sz = stencil(c[2], grid.dims[2], grid.stride[2]);
    const Voxel *p = voxels + sx.offset + sy.offset + sz.offset;
    const float wx = float(sx.weight), wy = float(sy.weight), wz = float(sz.weight);
    const auto lerp = [](float a, float b, float w) { return a + w * (b - a); };
    const auto along_x = [&](const Voxel *q) { return lerp(value(q[0]), value(q[sx.step]), wx); };
    const float y0 = lerp(along_x(p), along_x(p + sy.step), wy);
    const float y1 = lerp(along_x(p + sz.step), along_x(p + sz.step + sy.step), wy);
    return lerp(y0, y1, wz);
}

// Sample whose stencil lies inside the volume: c[a] in [0, dims[a] - 1) on every axis, so the
// integer part is the truncation and no index needs clamping (fast path). It gives the same value
// as sample_clamped() there.
template <typename Voxel, typename Value>
float sample_inside(const Voxel *voxels, std::ptrdiff_t sy, std::ptrdiff_t sz, const double c[3], Value value) {
    const int ix = int(c[0]), iy = int(c[1]), iz = int(c[2]);
    const float wx = float(c[0] - double(ix)), wy = float(c[1] - double(iy)), wz = float(c[2] - double(iz));
    const Voxel *p = voxels + ix + iy * sy + iz * sz;
    const auto lerp = [](float a, float b, float w) { return a + w * (b - a); };
    const float x00 = lerp(value(p[0]), value(p[1]), wx);
    const float x10 = lerp(value(p[sy]), value(p[sy + 1]), wx);
    const float x01 = lerp(value(p[sz]), value(p[sz + 1]), wx);
    const float x11 = lerp(value(p[sy + sz]), value(p[sy + sz + 1]), wx);
    return lerp(lerp(x00, x10, wy), lerp(x01, x11, wy), wz);
}

template <typename Voxel, typename Value>
double integrate(const Voxel *voxels, const VoxelGrid &grid, const IndexBox &clip, double step, const double p0[3],
                 const Ray &ray, Value value) {
    RaySamples samples;
    if (!plan_samples(source_faces(grid, clip, p0), 1.0 / step, ray, &samples)) return 0.0;

    double c0[3];
    double dc[3];
    for (int a = 0; a < 3; ++a) {
        c0[a] = (p0[a] - grid.origin_mm[a]) / grid.spacing_mm[a];
        dc[a] = ray.u[a] / grid.spacing_mm[a];
    }
    const double inner[3] = {double(grid.dims[0] - 1), double(grid.dims[1] - 1), double(grid.dims[2] - 1)};
    double sum = 0.0;
    // Sample count is (to - from + 1): fixed by the ray before the loop starts.
    for (double k = samples.from; k <= samples.to; k += 1.0) {
        const double weight = sample_weight(samples, step, k);
        const double t = (k + 0.5) * step;
        const double c[3] = {c0[0] + t * dc[0], c0[1] + t * dc[1], c0[2] + t * dc[2]};
        const bool inside = c[0] >= 0.0 && c[0] < inner[0] && c[1] >= 0.0 && c[1] < inner[1] && c[2] >= 0.0 &&
                            c[2] < inner[2];
        const float value_here = inside ? sample_inside(voxels, grid.stride[1], grid.stride[2], c, value)
                                        : sample_clamped(voxels, grid, c, value);
        sum += weight * double(value_here);
    }
    return sum;
}

}  // namespace

double trilinear_line_integral(const VoxelGrid &grid, const IndexBox &clip, double step_mm, const double source[3],
                               const double target[3]) {
    if (clip.empty()) return 0.0;
    Ray ray;
    if (!make_ray(source, target, &ray)) return 0.0;
    double sum;
    if (grid.voxel_type == VoxelType::i16_hu && grid.mu_of_hu != nullptr) {
        const float *mu_of_hu = grid.mu_of_hu;  // a calibration curve: mu of each corner, then interpolated
        sum = integrate(static_cast<const std::int16_t *>(grid.voxels), grid, clip, step_mm, source, ray,
                        [mu_of_hu](std::int16_t hu) { return mu_of_hu[int(hu) + calibration_table_offset]; });
    } else if (grid.voxel_type == VoxelType::i16_hu)
        sum = integrate(static_cast<const std::int16_t *>(grid.voxels), grid, clip, step_mm, source, ray,
                        [](std::int16_t hu) { return hu_kernel_value(hu); });
    else
        sum = integrate(static_cast<const float *>(grid.voxels), grid, clip, step_mm, source, ray,
                        [](float mu) { return mu; });
    return sum * grid.mu_per_value;
}

}  // namespace drr
