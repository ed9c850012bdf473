// SPDX-License-Identifier: Apache-2.0
#pragma once
// What the two trilinear kernels share: which samples a ray takes and what each weighs. The scalar
// reference (trilinear.cpp) and the packet kernel (trilinear_packet.cpp) both plan their rays with
// these functions, so they integrate the same samples with the same weights.
#include <cmath>

#include "drr/common/volume.hpp"

namespace drr::trilinear_detail {

// fmin and fmax for the numbers here, never NaN (std::fmin may be a library call).
inline double min_of(double a, double b) { return b < a ? b : a; }
inline double max_of(double a, double b) { return a < b ? b : a; }

struct Interval {
    double begin, end;  // in mm from the source
    bool empty() const { return !(begin < end); }
};

// The segment from a source to a target: its length (mm) and unit direction.
struct Ray {
    double length;
    double u[3];
    double inverse_u[3];  // 1 / u[a] where u[a] != 0
};

// False for a segment of zero length.
inline bool make_ray(const double source[3], const double target[3], Ray *out) {
    const double d[3] = {target[0] - source[0], target[1] - source[1], target[2] - source[2]};
    const double length = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(length > 0.0)) return false;
    Ray ray;
    ray.length = length;
    const double inverse_length = 1.0 / length;
    for (int a = 0; a < 3; ++a) {
        ray.u[a] = d[a] * inverse_length;
        ray.inverse_u[a] = d[a] != 0.0 ? length / d[a] : 0.0;
    }
    *out = ray;
    return true;
}

// The faces of a box of voxel centres lo - margin .. hi + margin (in voxels), relative to a
// source p0: per axis, face - p0 in mm.
struct BoxFaces {
    double low[3], high[3];
};

inline BoxFaces box_faces(const VoxelGrid &grid, const IndexBox &box, double margin, const double p0[3]) {
    BoxFaces f;
    for (int a = 0; a < 3; ++a) {
        f.low[a] = grid.origin_mm[a] + (double(box.lo[a]) - margin) * grid.spacing_mm[a] - p0[a];
        f.high[a] = grid.origin_mm[a] + (double(box.hi[a]) + margin) * grid.spacing_mm[a] - p0[a];
    }
    return f;
}

// Part of the ray from the source inside the box.
inline Interval clip_to_box(const BoxFaces &box, const Ray &ray) {
    Interval t{0.0, ray.length};
    for (int a = 0; a < 3; ++a) {
        if (ray.u[a] == 0.0) {
            if (!(box.low[a] <= 0.0 && box.high[a] > 0.0)) return Interval{0.0, 0.0};
            continue;
        }
        const double t_low = box.low[a] * ray.inverse_u[a];
        const double t_high = box.high[a] * ray.inverse_u[a];
        t.begin = max_of(t.begin, min_of(t_low, t_high));
        t.end = min_of(t.end, max_of(t_low, t_high));
    }
    return t;
}

// floor and ceil of finite x (std::floor is a long sequence or a call without SSE4.1). From 2^52
// on, every double is an integer.
inline double floor_of(double x) {
    if (!(x > -4503599627370496.0 && x < 4503599627370496.0)) return x;
    const double t = double(static_cast<long long>(x));
    return t > x ? t - 1.0 : t;
}
inline double ceil_of(double x) {
    if (!(x > -4503599627370496.0 && x < 4503599627370496.0)) return x;
    const double t = double(static_cast<long long>(x));
    return t < x ? t + 1.0 : t;
}

// What the rays from one source need to know of the grid: the faces of the volume box and of
// the box beyond which stencils read air only (1.5 voxels outside the clip box).
struct SourceFaces {
    BoxFaces volume, tissue;
};

inline SourceFaces source_faces(const VoxelGrid &grid, const IndexBox &clip, const double p0[3]) {
    return SourceFaces{box_faces(grid, grid.whole(), 0.5, p0), box_faces(grid, clip, 1.5, p0)};
}

// The samples of one ray. Sample k sits at (k + 1/2) * step from the source and stands for the
// step [k * step, (k + 1) * step); it weighs the length of that step inside the volume box, so
// `step` for all samples but the first and the last. Only samples from..to are integrated: the
// stencils of the others, beyond 1.5 voxels outside the clip box, read air alone.
struct RaySamples {
    Interval inside;     // the ray inside the volume box
    double first, last;  // samples whose step overlaps the volume box (integers)
    double from, to;     // the ones of these that may read tissue (integers)
};

// False when the ray integrates no sample (it misses the volume or the clip box).
// `per_mm` is 1 / step.
inline bool plan_samples(const SourceFaces &faces, double per_mm, const Ray &ray, RaySamples *out) {
    const Interval inside = clip_to_box(faces.volume, ray);
    if (inside.empty()) return false;
    const Interval tissue = clip_to_box(faces.tissue, ray);
    if (tissue.empty()) return false;
    RaySamples s;
    s.inside = inside;
    s.first = floor_of(inside.begin * per_mm);
    s.last = ceil_of(inside.end * per_mm) - 1.0;
    s.from = max_of(s.first, floor_of(tissue.begin * per_mm));
    s.to = min_of(s.last, ceil_of(tissue.end * per_mm) - 1.0);
    *out = s;
    return s.from <= s.to;
}

// Weight (mm) of sample k of the ray: the length of its step inside the volume box.
inline double sample_weight(const RaySamples &s, double step, double k) {
    if (k == s.first || k == s.last) return min_of((k + 1.0) * step, s.inside.end) - max_of(k * step, s.inside.begin);
    return step;
}

}  // namespace drr::trilinear_detail
