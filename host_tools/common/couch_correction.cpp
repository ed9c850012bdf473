// SPDX-License-Identifier: Apache-2.0
#include "common/couch_correction.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "common/names.hpp"
#include "common/parse.hpp"
#include "common/register_setup.hpp"

namespace drr::tools {

namespace {

using ct::Matrix3;

const Named<CouchDof> dofs[] = {{"4dof", CouchDof::four}, {"6dof", CouchDof::six}};

constexpr double degrees_per_radian = 180.0 / M_PI;

// Rz(rz) Ry(ry) Rx(rx), degrees: pose_rotation's matrix, so that an angle means here what it
// means in a pose.
Matrix3 rotation(double rx, double ry, double rz) {
    const auto rows = pose_rotation(drr_pose{rx, ry, rz, 0.0, 0.0, 0.0});
    Matrix3 m{};
    for (std::size_t i = 0; i < 3; ++i)
        for (std::size_t j = 0; j < 3; ++j) m[3 * i + j] = rows[i][j];
    return m;
}

Matrix3 transposed(const Matrix3 &m) { return {m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8]}; }

// The rotation the couch makes, in the fixed axes: the IEC chain Rz(theta) Rx(pitch) Ry(roll)
// about the table top's axes, which are the fixed ones turned by the patient support angle.
Matrix3 made_rotation(const CouchCorrection &c) {
    const Matrix3 turn = rotation(0.0, 0.0, c.patient_support_deg);
    const Matrix3 chain =
        ct::times(rotation(0.0, 0.0, c.rotation_deg), ct::times(rotation(c.pitch_deg, 0.0, 0.0), rotation(0.0, c.roll_deg, 0.0)));
    return ct::times(turn, ct::times(chain, transposed(turn)));
}

struct ChainAngles {
    double theta, psi, phi;
};

// theta, psi, phi of m = Rz(theta) Rx(psi) Ry(phi), with |psi| <= 90 degrees: m's third row is
// (-cos psi sin phi, sin psi, cos psi cos phi), its second column (-sin theta cos psi,
// cos theta cos psi, sin psi).
ChainAngles chain_angles(const Matrix3 &m) {
    return {std::atan2(-m[1], m[4]) * degrees_per_radian, std::asin(std::clamp(m[7], -1.0, 1.0)) * degrees_per_radian,
            std::atan2(-m[6], m[8]) * degrees_per_radian};
}

void check_finite(double value, const std::string &what) {
    if (!std::isfinite(value)) throw std::invalid_argument("couch correction: " + what + " is not finite");
}

}  // namespace

CouchDof couch_dof_from_name(const std::string &name) { return value_named(dofs, name, "couch degrees of freedom"); }
const char *couch_dof_name(CouchDof dof) { return name_of(dofs, dof); }

CouchCorrection couch_correction(const drr_pose &found, const drr_pose &start, CouchDof dof, double patient_support_deg) {
    const std::array<double, 6> p = pose_values(found), s = pose_values(start);
    for (std::size_t k = 0; k < 6; ++k) {
        check_finite(p[k], std::string("found ") + pose_parameter_names[k]);
        check_finite(s[k], std::string("start ") + pose_parameter_names[k]);
    }
    check_finite(patient_support_deg, "patient support angle");
    const Matrix3 needed = ct::times(rotation(s[0], s[1], s[2]), transposed(rotation(p[0], p[1], p[2])));
    const Matrix3 turn = rotation(0.0, 0.0, patient_support_deg);
    const ChainAngles a = chain_angles(ct::times(transposed(turn), ct::times(needed, turn)));

    CouchCorrection c;
    c.dof = dof;
    c.patient_support_deg = patient_support_deg;
    c.rotation_deg = a.theta;
    (dof == CouchDof::six ? c.pitch_deg : c.residual_pitch_deg) = a.psi;
    (dof == CouchDof::six ? c.roll_deg : c.residual_roll_deg) = a.phi;
    // d = R^T t_S - t_P with R what the couch makes: the plan's isocentre point lands where S puts it.
    const Point3 back = ct::times(transposed(made_rotation(c)), Point3{s[3], s[4], s[5]});
    const Point3 d = ct::times(transposed(turn), Point3{back[0] - p[3], back[1] - p[4], back[2] - p[5]});
    c.lateral_mm = d[0];
    c.longitudinal_mm = d[1];
    c.vertical_mm = d[2];
    return c;
}

CouchCorrection couch_correction(const drr_pose &found, const drr_pose &free, const drr_pose &start, CouchDof dof,
                                 double patient_support_deg) {
    CouchCorrection c = couch_correction(found, start, dof, patient_support_deg);
    if (dof == CouchDof::four) {
        const CouchCorrection left = couch_correction(free, start, dof, patient_support_deg);
        c.residual_pitch_deg = left.residual_pitch_deg;
        c.residual_roll_deg = left.residual_roll_deg;
    }
    return c;
}

Point3 couch_moved(const CouchCorrection &c, const Point3 &room) {
    const Point3 d =
        ct::times(rotation(0.0, 0.0, c.patient_support_deg), Point3{c.lateral_mm, c.longitudinal_mm, c.vertical_mm});
    return ct::times(made_rotation(c), Point3{room[0] + d[0], room[1] + d[1], room[2] + d[2]});
}

drr_search_space couch_search_space(const drr_search_space &scene, const drr_pose &start, CouchDof dof) {
    const std::array<double, 6> s = pose_values(start);
    for (std::size_t k = 0; k < 6; ++k)
        if (!(scene.lo[k] <= s[k] && s[k] <= scene.hi[k]))
            throw std::invalid_argument(std::string("start pose ") + pose_parameter_names[k] + " = " + format("%g", s[k]) +
                                        " lies outside the search space [" + format("%g", scene.lo[k]) + ", " +
                                        format("%g", scene.hi[k]) + "]");
    drr_search_space out = scene;
    if (dof == CouchDof::four)
        for (std::size_t k = 0; k < 2; ++k) out.lo[k] = out.hi[k] = s[k];  // rx, ry
    return out;
}

std::string couch_json(const CouchCorrection &c) {
    const std::pair<const char *, double> fields[] = {{"patient_support_deg", c.patient_support_deg},
                                                      {"lateral_mm", c.lateral_mm},
                                                      {"longitudinal_mm", c.longitudinal_mm},
                                                      {"vertical_mm", c.vertical_mm},
                                                      {"rotation_deg", c.rotation_deg},
                                                      {"pitch_deg", c.pitch_deg},
                                                      {"roll_deg", c.roll_deg},
                                                      {"residual_pitch_deg", c.residual_pitch_deg},
                                                      {"residual_roll_deg", c.residual_roll_deg}};
    std::string out = "\"couch\": {\"dof\": " + std::to_string(couch_dof_count(c.dof));
    for (const auto &[key, value] : fields) out += std::string(", \"") + key + "\": " + format("%.6f", value);
    return out + "}";
}

std::string couch_summary(const CouchCorrection &c) {
    std::string out = format("couch: lat %+.2f mm, long %+.2f, vert %+.2f, rotation %+.2f deg", c.lateral_mm,
                             c.longitudinal_mm, c.vertical_mm, c.rotation_deg);
    if (c.dof == CouchDof::six) out += format(", pitch %+.2f, roll %+.2f deg", c.pitch_deg, c.roll_deg);
    else
        out += format("; residual pitch %+.2f deg, roll %+.2f deg (4-DoF couch cannot correct)", c.residual_pitch_deg,
                      c.residual_roll_deg);
    if (c.patient_support_deg != 0.0) out += format(" (table-top axes at patient support %.1f deg)", c.patient_support_deg);
    return out;
}

}  // namespace drr::tools
