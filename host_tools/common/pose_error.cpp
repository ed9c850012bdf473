// SPDX-License-Identifier: Apache-2.0
#include "common/pose_error.hpp"

#include <cmath>

namespace drr::tools {

std::array<Point3, 3> pose_rotation(const drr_pose &p) {
    const double d = M_PI / 180.0;
    const double cx = std::cos(p.rx_deg * d), sx = std::sin(p.rx_deg * d), cy = std::cos(p.ry_deg * d),
                 sy = std::sin(p.ry_deg * d), cz = std::cos(p.rz_deg * d), sz = std::sin(p.rz_deg * d);
    return {{{cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx},
             {sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx},
             {-sy, cy * sx, cy * cx}}};
}

Point3 pose_to_room(const drr_pose &p, const Point3 &x, const Point3 &c) {
    const auto r = pose_rotation(p);
    const double t[3] = {p.tx_mm, p.ty_mm, p.tz_mm};
    Point3 out{};
    for (int i = 0; i < 3; ++i) {
        out[i] = t[i];
        for (int j = 0; j < 3; ++j) out[i] += r[i][j] * (x[j] - c[j]);
    }
    return out;
}

std::vector<Point3> target_points(const CtInput &ct) {
    std::vector<Point3> points;
    const auto &v = ct.voxels;
    for (int k = 0; k < 5; ++k)
        for (int j = 0; j < 5; ++j)
            for (int i = 0; i < 5; ++i) {
                const int index[3] = {i, j, k};
                Point3 at{};
                for (int a = 0; a < 3; ++a) at[a] = (0.2 + 0.15 * index[a]) * double(v.dims[a] - 1);
                points.push_back(ct.voxel_point(at));
            }
    return points;
}

double mtre(const drr_pose &found, const drr_pose &truth, const std::vector<Point3> &points, const Point3 &isocenter) {
    double sum = 0.0;
    for (const Point3 &p : points) {
        const Point3 a = pose_to_room(found, p, isocenter), b = pose_to_room(truth, p, isocenter);
        sum += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
    }
    return sum / double(points.size());
}

}  // namespace drr::tools
