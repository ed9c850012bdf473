// SPDX-License-Identifier: Apache-2.0
#pragma once
// How far a registered pose lies from the truth, as the registration literature measures it: the
// mean target registration error (mTRE) over points spread through the CT.
#include <array>
#include <vector>

#include "common/ct_input.hpp"
#include "drr/drr.h"

namespace drr::tools {

using Point3 = std::array<double, 3>;

// R = Rz Ry Rx (degrees), as drr.h defines the pose; rows of the matrix.
std::array<Point3, 3> pose_rotation(const drr_pose &p);

// x_room = R (x_ct - c) + t: the CT point x of a patient at pose p, c the CT point at the isocentre.
Point3 pose_to_room(const drr_pose &p, const Point3 &x, const Point3 &c);

// Targets spread through the middle of the CT: a 5 x 5 x 5 grid over its central 60%, CT frame.
std::vector<Point3> target_points(const CtInput &ct);

// Mean distance between the targets placed by `found` and by `truth` (mm).
double mtre(const drr_pose &found, const drr_pose &truth, const std::vector<Point3> &points, const Point3 &isocenter);

}  // namespace drr::tools
