// SPDX-License-Identifier: Apache-2.0
#pragma once
// Pose, view checks and the rays of a view expressed in the CT frame.
#include <Eigen/Core>

#include "drr/common/status.hpp"
#include "drr/common/types.hpp"
#include "drr/common/volume.hpp"

namespace drr {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

inline Vec3 vec(const double v[3]) { return Vec3(v[0], v[1], v[2]); }

// Corner `index` (0..7: bit a picks high on axis a) of the box [low, high].
inline Vec3 box_corner(const Vec3 &low, const Vec3 &high, int index) {
    return Vec3((index & 1) ? high.x() : low.x(), (index & 2) ? high.y() : low.y(), (index & 4) ? high.z() : low.z());
}

// R = Rz(rz) * Ry(ry) * Rx(rx), angles in degrees.
Mat3 rotation_from_pose(const Pose &pose);

// Detector axes must be unit and orthogonal within this tolerance.
inline constexpr double axis_tolerance = 1e-6;

Status check_pose(const Pose &pose);
// Checks a view on its own and against the configured detector size.
Status check_view(const ViewDesc &view, const Config &config);

// The gantry shorthand of the C API (drr_view_from_gantry): rotation g about the room y axis.
Status view_from_gantry(double sad_mm, double sid_mm, double gantry_deg, int cols, int rows, double pixel_mm,
                        ViewDesc *out);

// Every ray of a view, in the CT frame: ray (a, b) runs from `source` to
// `first_pixel + a * col_step + b * row_step`.
struct RayFan {
    Vec3 source = Vec3::Zero();
    Vec3 first_pixel = Vec3::Zero();
    Vec3 col_step = Vec3::Zero();
    Vec3 row_step = Vec3::Zero();
    int cols = 0;
    int rows = 0;

    Vec3 pixel(int a, int b) const { return first_pixel + double(a) * col_step + double(b) * row_step; }
};

// Moves the view into the CT frame of a CT placed at `pose` about `isocenter_ct`:
// x_ct = R^T * (x_room - t) + isocenter_ct.
RayFan ray_fan_in_ct(const ViewDesc &view, const Pose &pose, const Vec3 &isocenter_ct);

// The voxel axes in the CT frame (the columns: VoxelGrid::direction).
Mat3 direction_of(const VoxelGrid &grid);

// A CT-frame point in the grid frame: origin + D^T * (x_ct - origin).
Vec3 point_in_grid(const VoxelGrid &grid, const Vec3 &x_ct);

// A CT-frame fan in the grid frame, where the kernels walk; returned as it is for an axis-aligned
// grid, so that such a CT's images do not change by a rounding.
RayFan fan_in_grid(const RayFan &fan, const VoxelGrid &grid);

}  // namespace drr
