// SPDX-License-Identifier: Apache-2.0
#pragma once
// Light-field DRRs: each pixel's ray is mapped to slab coordinates (u, v, s, t) and its line
// integral interpolated quadrilinearly from the 16 slab samples around it.
#include <cstddef>

#include "drr/common/geometry.hpp"
#include "drr/common/status.hpp"
#include "drr/lightfield/slab_geometry.hpp"
#include "drr/lightfield/slab_values.hpp"

namespace drr {

// A slab's samples in memory (borrowed): sample (iu, iv, is, it) at index
// ((iu * v.count + iv) * t.count + it) * s.count + is, s fastest, so that the neighbouring
// pixels of one pose, which share (u, v), read neighbouring memory.
struct Slab {
    SlabGeometry geometry;
    SlabValueType type = SlabValueType::f32;
    double scale = 1.0;  // u16: line integral per unit; 1 otherwise
    // 16-bit types: the 2 bytes before `samples` must be readable too (in a blob they are the
    // header's), as the AVX2 kernel reads 32-bit words that end at a sample.
    const void *samples = nullptr;
};

inline std::size_t slab_sample_index(const SlabGeometry &g, int iu, int iv, int is, int it) {
    return ((std::size_t(iu) * std::size_t(g.v.count) + std::size_t(iv)) * std::size_t(g.t.count) +
            std::size_t(it)) * std::size_t(g.s.count) + std::size_t(is);
}

// One image's rays in slab grid units. For pixel (a, b), with w = p(a, b) - source (affine in a,
// b): x = (axis_u . w) / (n . w), y = (axis_v . w) / (n . w), and the grid coordinates are
// affine in x (u, s) and y (v, t): one division per pixel.
struct Affine2 {
    double at0 = 0.0, per_a = 0.0, per_b = 0.0;  // value at pixel (0, 0), its change per column, per row
    double at(double a, double b) const { return at0 + a * per_a + b * per_b; }
};

struct LightfieldImage {
    Affine2 along_u, along_v, depth;  // axis_u . w, axis_v . w, n . w
    double u0 = 0.0, u_per_x = 0.0, v0 = 0.0, v_per_y = 0.0;  // grid u = u0 + u_per_x * x, v likewise in y
    double s0 = 0.0, s_per_x = 0.0, t0 = 0.0, t_per_y = 0.0;
    bool wide = false;  // 8 pixels at a time with AVX2 gathers (lightfield_avx2.cpp)
};

// Plans the image of `fan` (a view at some pose, CT frame). Status::range when a ray of the image
// leaves the slab's samples (the image's corner rays bound all others: the map from pixel to
// plane is projective with a positive denominator) or runs away from the detector side.
Status plan_lightfield_image(const Slab &slab, const RayFan &fan, LightfieldImage *out);

// Pixels a0 .. a1 - 1 of image row b.
void lightfield_row(const Slab &slab, const LightfieldImage &image, int b, int a0, int a1, float *row);

// The AVX2 copy of the row kernel (same bits), for x86-64 builds whose baseline lacks AVX2.
namespace lightfield_detail {
bool avx2_kernel_available();
// Does pixels a0, a0 + 8, ... in blocks of 8 while a whole block fits before a1; returns the
// first pixel it left to the scalar kernel. Sample indices must fit int32 (plan checks).
int row_avx2(const Slab &slab, const LightfieldImage &image, int b, int a0, int a1, float *row);
}  // namespace lightfield_detail

}  // namespace drr
