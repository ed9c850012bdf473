// SPDX-License-Identifier: Apache-2.0
#include "drr/lightfield/lightfield.hpp"

#include <cmath>
#include <cstdint>

namespace drr {
namespace {

Affine2 affine_of(const Vec3 &axis, const RayFan &fan) {
    return Affine2{axis.dot(fan.first_pixel - fan.source), axis.dot(fan.col_step), axis.dot(fan.row_step)};
}

// Lower sample index and weight of the upper one along an axis of `count` (>= 2) samples. The
// clamps keep reads inside the slab for coordinates that rounding puts a hair outside it. A
// weight within 2^-24 of 0 becomes 0, as float rounding makes one within 2^-25 of 1 a 1: a ray
// through a sample then reads that sample alone, exactly.
inline int cell_of(double g, int count, float *weight) {
    // floor() without a library call (x86-64 before SSE4.1 has no rounding instruction): the
    // clamps come first (a NaN goes to cell 0), so the conversion truncates a value in range.
    const double clamped = !(g >= 0.0) ? 0.0 : g > double(count - 2) ? double(count - 2) : g;
    const double cell = double(int(clamped));
    double w = g - cell;
    w = w < 0x1p-24 ? 0.0 : w > 1.0 ? 1.0 : w;
    *weight = float(w);
    return int(cell);
}

// (1 - w) a + w b: exactly a at w = 0 and exactly b at w = 1.
inline float blend(float a, float b, float w) { return (1.0f - w) * a + w * b; }

template <typename Read>
void row_with(const SlabGeometry &g, const LightfieldImage &im, int b, int a0, int a1, float unit, Read read,
              float *row) {
    const std::size_t step_s = 1, step_t = std::size_t(g.s.count);
    const std::size_t step_v = step_t * std::size_t(g.t.count), step_u = step_v * std::size_t(g.v.count);
    for (int a = a0; a < a1; ++a) {
        const double per_depth = 1.0 / im.depth.at(a, b);
        const double x = im.along_u.at(a, b) * per_depth, y = im.along_v.at(a, b) * per_depth;
        float wu, wv, ws, wt;
        const int iu = cell_of(im.u0 + im.u_per_x * x, g.u.count, &wu);
        const int iv = cell_of(im.v0 + im.v_per_y * y, g.v.count, &wv);
        const int is = cell_of(im.s0 + im.s_per_x * x, g.s.count, &ws);
        const int it = cell_of(im.t0 + im.t_per_y * y, g.t.count, &wt);
        const std::size_t base = slab_sample_index(g, iu, iv, is, it);
        // Bilinear in (s, t) at each of the four (u, v) corners, then bilinear in (u, v).
        float corner[4];
        for (int c = 0; c < 4; ++c) {
            const std::size_t at = base + ((c & 2) ? step_u : 0) + ((c & 1) ? step_v : 0);
            const float low = blend(read(at), read(at + step_s), ws);
            const float high = blend(read(at + step_t), read(at + step_t + step_s), ws);
            corner[c] = blend(low, high, wt);
        }
        row[a] = blend(blend(corner[0], corner[1], wv), blend(corner[2], corner[3], wv), wu) * unit;
    }
}

}  // namespace

Status plan_lightfield_image(const Slab &slab, const RayFan &fan, LightfieldImage *out) {
    const SlabGeometry &g = slab.geometry;
    LightfieldImage im;
    im.along_u = affine_of(g.axis_u, fan);
    im.along_v = affine_of(g.axis_v, fan);
    im.depth = affine_of(g.normal, fan);
    // u = axis_u . (source - focal_origin) + (n . (focal_origin - source)) * x, and so on.
    const double focal_depth = g.normal.dot(g.focal_origin - fan.source);
    const double image_depth = g.normal.dot(g.image_origin - fan.source);
    im.u_per_x = focal_depth / g.u.step;
    im.u0 = (g.axis_u.dot(fan.source - g.focal_origin) - g.u.first) / g.u.step;
    im.v_per_y = focal_depth / g.v.step;
    im.v0 = (g.axis_v.dot(fan.source - g.focal_origin) - g.v.first) / g.v.step;
    im.s_per_x = image_depth / g.s.step;
    im.s0 = (g.axis_u.dot(fan.source - g.image_origin) - g.s.first) / g.s.step;
    im.t_per_y = image_depth / g.t.step;
    im.t0 = (g.axis_v.dot(fan.source - g.image_origin) - g.t.first) / g.t.step;

    const double corners[4][2] = {
        {0, 0}, {double(fan.cols - 1), 0}, {0, double(fan.rows - 1)}, {double(fan.cols - 1), double(fan.rows - 1)}};
    const auto inside = [](double grid, int count) { return grid >= 0.0 && grid <= double(count - 1); };
    for (const auto &c : corners) {
        const double depth = im.depth.at(c[0], c[1]);
        if (!(depth > 0.0)) return Status::range;
        const double x = im.along_u.at(c[0], c[1]) / depth, y = im.along_v.at(c[0], c[1]) / depth;
        if (!inside(im.u0 + im.u_per_x * x, g.u.count) || !inside(im.v0 + im.v_per_y * y, g.v.count) ||
            !inside(im.s0 + im.s_per_x * x, g.s.count) || !inside(im.t0 + im.t_per_y * y, g.t.count))
            return Status::range;
    }
    // The AVX2 kernel indexes samples with int32 gathers.
    im.wide = g.samples() < 2147483648.0 && lightfield_detail::avx2_kernel_available();
    *out = im;
    return Status::ok;
}

void lightfield_row(const Slab &slab, const LightfieldImage &image, int b, int a0, int a1, float *row) {
    const SlabGeometry &g = slab.geometry;
    if (image.wide) a0 = lightfield_detail::row_avx2(slab, image, b, a0, a1, row);
    switch (slab.type) {
    case SlabValueType::f32: {
        const auto *p = static_cast<const float *>(slab.samples);
        row_with(g, image, b, a0, a1, 1.0f, [p](std::size_t i) { return p[i]; }, row);
        return;
    }
    case SlabValueType::f16: {
        const auto *p = static_cast<const std::uint16_t *>(slab.samples);
        row_with(g, image, b, a0, a1, 1.0f, [p](std::size_t i) { return half_to_float(p[i]); }, row);
        return;
    }
    case SlabValueType::u16: {
        // Units are interpolated as they are and scaled once per pixel.
        const auto *p = static_cast<const std::uint16_t *>(slab.samples);
        row_with(g, image, b, a0, a1, float(slab.scale), [p](std::size_t i) { return float(p[i]); }, row);
        return;
    }
    }
}

}  // namespace drr
