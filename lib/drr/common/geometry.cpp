// SPDX-License-Identifier: Apache-2.0
#include "drr/common/geometry.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "drr/common/trig.hpp"

namespace drr {
namespace {

bool all_finite(const double *values, int count) {
    for (int i = 0; i < count; ++i)
        if (!std::isfinite(values[i])) return false;
    return true;
}

bool within_limits(const double *values, int count) {
    for (int i = 0; i < count; ++i)
        if (std::abs(values[i]) > max_coordinate_mm) return false;
    return true;
}

}  // namespace

Mat3 rotation_from_pose(const Pose &pose) {
    // The library's own sine and cosine (trig.hpp): the same rotation on every target.
    double sx, cx, sy, cy, sz, cz;
    sin_cos_degrees(pose.rx_deg, &sx, &cx);
    sin_cos_degrees(pose.ry_deg, &sy, &cy);
    sin_cos_degrees(pose.rz_deg, &sz, &cz);
    Mat3 rx, ry, rz;
    rx << 1.0, 0.0, 0.0, 0.0, cx, -sx, 0.0, sx, cx;
    ry << cy, 0.0, sy, 0.0, 1.0, 0.0, -sy, 0.0, cy;
    rz << cz, -sz, 0.0, sz, cz, 0.0, 0.0, 0.0, 1.0;
    return rz * ry * rx;
}

Status check_pose(const Pose &pose) {
    const double values[6] = {pose.rx_deg, pose.ry_deg, pose.rz_deg, pose.tx_mm, pose.ty_mm, pose.tz_mm};
    if (!all_finite(values, 6)) return Status::not_finite;
    for (int k = 0; k < 3; ++k)
        if (std::abs(values[k]) > max_rotation_deg) return Status::argument;
    return within_limits(values + 3, 3) ? Status::ok : Status::argument;
}

Status check_view(const ViewDesc &view, const Config &config) {
    if (!all_finite(view.source_mm, 3) || !all_finite(view.detector_center_mm, 3) ||
        !all_finite(view.detector_u, 3) || !all_finite(view.detector_v, 3) || !all_finite(view.pixel_mm, 2))
        return Status::not_finite;
    if (view.cols < 1 || view.rows < 1 || !(view.pixel_mm[0] > 0.0) || !(view.pixel_mm[1] > 0.0))
        return Status::argument;
    if (view.cols > config.max_cols || view.rows > config.max_rows) return Status::capacity;
    const double extent[2] = {double(view.cols) * view.pixel_mm[0], double(view.rows) * view.pixel_mm[1]};
    if (!within_limits(view.source_mm, 3) || !within_limits(view.detector_center_mm, 3) || !within_limits(extent, 2))
        return Status::argument;

    const Vec3 u = vec(view.detector_u);
    const Vec3 v = vec(view.detector_v);
    if (std::abs(u.norm() - 1.0) > axis_tolerance || std::abs(v.norm() - 1.0) > axis_tolerance ||
        std::abs(u.dot(v)) > axis_tolerance)
        return Status::geometry;
    // The source must stand off the detector plane, else no ray reaches a pixel.
    const Vec3 normal = u.cross(v).normalized();
    const double source_distance = std::abs(normal.dot(vec(view.source_mm) - vec(view.detector_center_mm)));
    const double detector_extent =
        std::max(double(view.cols) * view.pixel_mm[0], double(view.rows) * view.pixel_mm[1]);
    if (!(source_distance > axis_tolerance * std::max(1.0, detector_extent))) return Status::geometry;
    return Status::ok;
}

Status view_from_gantry(double sad_mm, double sid_mm, double gantry_deg, int cols, int rows, double pixel_mm,
                        ViewDesc *out) {
    const double values[4] = {sad_mm, sid_mm, gantry_deg, pixel_mm};
    if (!all_finite(values, 4)) return Status::not_finite;
    if (!(sad_mm > 0.0) || !(sid_mm > 0.0) || !(pixel_mm > 0.0) || cols < 1 || rows < 1) return Status::argument;
    double sin_g, cos_g;
    sin_cos_degrees(gantry_deg, &sin_g, &cos_g);  // exact at multiples of 90 degrees
    const Vec3 beam_from(sin_g, 0.0, cos_g);       // isocentre towards the source
    const Vec3 source = sad_mm * beam_from;
    const Vec3 detector = -(sid_mm - sad_mm) * beam_from;
    const Vec3 u(cos_g, 0.0, -sin_g);
    const Vec3 v(0.0, -1.0, 0.0);
    ViewDesc view;
    for (int a = 0; a < 3; ++a) {
        view.source_mm[a] = source[a];
        view.detector_center_mm[a] = detector[a];
        view.detector_u[a] = u[a];
        view.detector_v[a] = v[a];
    }
    view.pixel_mm[0] = pixel_mm;
    view.pixel_mm[1] = pixel_mm;
    view.cols = cols;
    view.rows = rows;
    *out = view;
    return Status::ok;
}

RayFan ray_fan_in_ct(const ViewDesc &view, const Pose &pose, const Vec3 &isocenter_ct) {
    const Mat3 to_ct = rotation_from_pose(pose).transpose();
    const Vec3 t(pose.tx_mm, pose.ty_mm, pose.tz_mm);
    const Vec3 u = vec(view.detector_u) * view.pixel_mm[0];
    const Vec3 v = vec(view.detector_v) * view.pixel_mm[1];
    const Vec3 first_pixel_room =
        vec(view.detector_center_mm) - 0.5 * double(view.cols - 1) * u - 0.5 * double(view.rows - 1) * v;

    RayFan fan;
    fan.source = to_ct * (vec(view.source_mm) - t) + isocenter_ct;
    fan.first_pixel = to_ct * (first_pixel_room - t) + isocenter_ct;
    fan.col_step = to_ct * u;
    fan.row_step = to_ct * v;
    fan.cols = view.cols;
    fan.rows = view.rows;
    return fan;
}

Mat3 direction_of(const VoxelGrid &grid) {
    Mat3 d;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) d(r, c) = grid.direction[3 * r + c];
    return d;
}

Vec3 point_in_grid(const VoxelGrid &grid, const Vec3 &x_ct) {
    if (grid.axis_aligned) return x_ct;
    const Vec3 origin = vec(grid.origin_mm);
    return direction_of(grid).transpose() * (x_ct - origin) + origin;
}

RayFan fan_in_grid(const RayFan &fan, const VoxelGrid &grid) {
    if (grid.axis_aligned) return fan;
    const Mat3 to_grid = direction_of(grid).transpose();
    RayFan out = fan;
    out.source = point_in_grid(grid, fan.source);
    out.first_pixel = point_in_grid(grid, fan.first_pixel);
    out.col_step = to_grid * fan.col_step;
    out.row_step = to_grid * fan.row_step;
    return out;
}

}  // namespace drr
