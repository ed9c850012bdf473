// SPDX-License-Identifier: Apache-2.0
#include "drr/lightfield/slab_geometry.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace drr {
namespace {

constexpr int angle_samples = 9;  // per rotation axis, both ends included

struct Bounds {
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    void add(double x) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
    }
};

// Samples at reference + k * step covering [lo, hi] with one more on either side.
bool axis_covering(const Bounds &b, double reference, double step, SlabAxis *out) {
    const double k_lo = std::floor((b.lo - reference) / step) - 1.0;
    const double k_hi = std::ceil((b.hi - reference) / step) + 1.0;
    if (!(k_hi - k_lo + 1.0 <= double(max_slab_axis_samples))) return false;
    out->first = reference + k_lo * step;
    out->step = step;
    out->count = int(k_hi - k_lo + 1.0);
    return true;
}

}  // namespace

bool box_between_source_and_detector(const RayFan &fan, const Vec3 &low, const Vec3 &high) {
    Vec3 normal = fan.col_step.cross(fan.row_step).normalized();
    const Vec3 to_detector = fan.first_pixel - fan.source;
    if (normal.dot(to_detector) < 0.0) normal = -normal;
    const double source_to_detector = normal.dot(to_detector);
    for (int corner = 0; corner < 8; ++corner) {
        const double depth = normal.dot(box_corner(low, high, corner) - fan.source);
        if (!(depth > 0.0 && depth < source_to_detector)) return false;
    }
    return true;
}

bool slab_ray_of_line(const SlabGeometry &g, const Vec3 &from, const Vec3 &to, SlabRay *out) {
    const Vec3 d = to - from;
    const double along = g.normal.dot(d);
    if (!(along > 0.0)) return false;
    const Vec3 focal = from + (g.normal.dot(g.focal_origin - from) / along) * d;
    const Vec3 image = from + (g.normal.dot(g.image_origin - from) / along) * d;
    out->u = g.axis_u.dot(focal - g.focal_origin);
    out->v = g.axis_v.dot(focal - g.focal_origin);
    out->s = g.axis_u.dot(image - g.image_origin);
    out->t = g.axis_v.dot(image - g.image_origin);
    return true;
}

void slab_sample_line(const SlabGeometry &g, int iu, int iv, int is, int it, Vec3 *focal, Vec3 *image) {
    *focal = g.focal_origin + (g.u.first + double(iu) * g.u.step) * g.axis_u +
             (g.v.first + double(iv) * g.v.step) * g.axis_v;
    *image = g.image_origin + (g.s.first + double(is) * g.s.step) * g.axis_u +
             (g.t.first + double(it) * g.t.step) * g.axis_v;
}

double slab_far_depth(const SlabGeometry &g, const Vec3 &grid_low, const Vec3 &grid_high) {
    double deepest = 0.0;
    for (int corner = 0; corner < 8; ++corner) {
        deepest = std::max(deepest, g.normal.dot(box_corner(grid_low, grid_high, corner) - g.focal_origin));
    }
    return deepest + 1.0;
}

RayFan slab_slice_fan(const SlabGeometry &g, int iu, int iv, double far_depth) {
    Vec3 focal, image;
    slab_sample_line(g, iu, iv, 0, 0, &focal, &image);
    const double stretch = far_depth / g.normal.dot(g.image_origin - g.focal_origin);
    RayFan fan;
    fan.source = focal;
    fan.first_pixel = focal + stretch * (image - focal);
    fan.col_step = (stretch * g.s.step) * g.axis_u;
    fan.row_step = (stretch * g.t.step) * g.axis_v;
    fan.cols = g.s.count;
    fan.rows = g.t.count;
    return fan;
}

void slab_frame(const ViewDesc &view, const Vec3 &isocenter_ct, SlabGeometry *g) {
    g->axis_u = vec(view.detector_u);
    g->axis_v = vec(view.detector_v);
    g->normal = g->axis_u.cross(g->axis_v).normalized();
    const Vec3 source_room = vec(view.source_mm);
    if (g->normal.dot(vec(view.detector_center_mm) - source_room) < 0.0) g->normal = -g->normal;
    // At the identity pose x_ct = x_room + isocentre.
    g->focal_origin = source_room + isocenter_ct;
    g->image_origin = isocenter_ct;
}

Status plan_slab_geometry(const ViewDesc &view, const Vec3 &isocenter_ct, const SearchSpace &search,
                          const SlabSampling &sampling, const Vec3 &grid_low, const Vec3 &grid_high,
                          SlabGeometry *out) {
    for (int a = 0; a < 6; ++a) {
        if (!std::isfinite(search.lo[a]) || !std::isfinite(search.hi[a])) return Status::not_finite;
        if (!(search.lo[a] <= search.hi[a])) return Status::argument;
    }
    if (!std::isfinite(sampling.focal_mm) || !std::isfinite(sampling.image_mm)) return Status::not_finite;
    if (!(sampling.focal_mm > 0.0) || !(sampling.image_mm > 0.0)) return Status::argument;

    SlabGeometry g;
    slab_frame(view, isocenter_ct, &g);

    // The pixel (0, 0) ray of the identity pose anchors the image lattice.
    const Pose identity{0, 0, 0, 0, 0, 0};
    const RayFan at_rest = ray_fan_in_ct(view, identity, isocenter_ct);
    SlabRay anchor;
    if (!slab_ray_of_line(g, at_rest.source, at_rest.pixel(0, 0), &anchor)) return Status::geometry;

    Bounds u, v, s, t;
    const int corners[4][2] = {{0, 0}, {view.cols - 1, 0}, {0, view.rows - 1}, {view.cols - 1, view.rows - 1}};
    const auto angle = [&](int axis, int k) {
        if (search.lo[axis] == search.hi[axis]) return search.lo[axis];
        return search.lo[axis] + (search.hi[axis] - search.lo[axis]) * double(k) / double(angle_samples - 1);
    };
    for (int kx = 0; kx < angle_samples; ++kx)
        for (int ky = 0; ky < angle_samples; ++ky)
            for (int kz = 0; kz < angle_samples; ++kz)
                for (int shift = 0; shift < 8; ++shift) {
                    const Pose pose{angle(0, kx), angle(1, ky), angle(2, kz),
                                    (shift & 1) ? search.hi[3] : search.lo[3], (shift & 2) ? search.hi[4] : search.lo[4],
                                    (shift & 4) ? search.hi[5] : search.lo[5]};
                    const RayFan fan = ray_fan_in_ct(view, pose, isocenter_ct);
                    if (!box_between_source_and_detector(fan, grid_low, grid_high)) return Status::geometry;
                    for (const auto &c : corners) {
                        SlabRay r;
                        if (!slab_ray_of_line(g, fan.source, fan.pixel(c[0], c[1]), &r)) return Status::geometry;
                        u.add(r.u);
                        v.add(r.v);
                        s.add(r.s);
                        t.add(r.t);
                    }
                }
    if (!axis_covering(u, 0.0, sampling.focal_mm, &g.u) || !axis_covering(v, 0.0, sampling.focal_mm, &g.v) ||
        !axis_covering(s, anchor.s, sampling.image_mm, &g.s) || !axis_covering(t, anchor.t, sampling.image_mm, &g.t))
        return Status::argument;
    if (!(g.samples() <= max_slab_samples)) return Status::argument;
    *out = g;
    return Status::ok;
}

}  // namespace drr
