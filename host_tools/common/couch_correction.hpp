// SPDX-License-Identifier: Apache-2.0
#pragma once
// The couch motion that brings a registered patient back to where the search started, in the
// terms of IEC 61217 and DICOM: table-top translations, the patient support (couch) rotation,
// table-top pitch and roll; for a 6-degree-of-freedom couch and for a 4-degree-of-freedom one
// (translations and couch rotation), which leaves pitch and roll as residuals.
//
// What it computes. The registration finds the pose P of the CT in the room,
// x_room = R_P (x_ct - c) + t_P (drr.h, drr_pose; docs/conventions.md), in the IEC 61217 FIXED
// axes: X_f to the right of one at the couch foot facing the gantry, Y_f toward the gantry, Z_f
// up, the isocentre at the origin; c is the planned isocentre, so t_P is where the plan's
// isocentre point of the patient lies. The start pose S is where the search began (usually the
// identity: the patient as planned). The couch must move every patient point from where P puts
// it to where S puts it: the motion C = S o P^-1, of rotation R_C = R_S R_P^T.
//
// How a couch performs it (isocentric, as 6-DoF couches take a correction: Varian PerfectPitch,
// Elekta HexaPOD, the "couch shifts" of Brainlab ExacTrac; rotations about the isocentre, the
// couch making whatever axis motions its own pivots need):
//   1. translate the patient by d = (lateral, longitudinal, vertical) along the table-top axes;
//   2. rotate the patient about the isocentre (the room origin) by R_C, which the couch makes
//      in the order of the IEC chain FIXED -> PATIENT SUPPORT -> TABLE TOP: the patient support
//      rotation theta about the vertical axis Z_s = Z_f, then the table-top pitch psi about the
//      turned table top's X_t axis, then its roll phi about the pitched table top's Y_t axis:
//          R_C = Rz(theta) Rx(psi) Ry(phi)      (at patient support angle 0; see below)
//      (as rotations about the fixed axes: roll first, then pitch, then the couch rotation).
// So a patient point y goes to R_C (y + d), and d = R_C^T t_S - t_P puts the plan's isocentre
// point exactly where S puts it; with S's translation zero (as usual), d = -t_P: the target's
// displacement, reversed, the same for 4 and 6 degrees of freedom. Angles are decomposed with
// |psi| < 90 degrees (a couch pitches a few degrees at most).
//
// Signs (right-handed rotations, positive = clockwise seen from the origin looking along the
// positive axis):
//   - DICOM PS3.3 C.8.8.14.12 (https://dicom.nema.org/medical/dicom/current/output/chtml/part03/sect_C.8.8.14.12.html):
//     "The Table Top Pitch Angle is defined as the rotation of the coordinate axes Yt, Zt about
//     axis Xt by an angle psi_t ... An increase in the value of angle psi_t corresponds to the
//     clockwise rotation of the Table Top as viewed from the Table Top coordinate system origin
//     along the positive Xt axis." Roll likewise about Yt; "The Pitch Angle rotation is applied
//     before the Roll Angle rotation." (the same text in C.8.8.25.6.2 of older editions).
//     So a positive pitch raises the +Y_t end (the gantry end: the head of a head-first patient),
//     a positive roll lowers the +X_t side (the patient's left for HFS).
//   - DICOM PS3.3 C.36.1.1.5, Continuous Rotation Angle (quoted at
//     https://dicom.innolitics.com/ciods/c-arm-photon-electron-radiation/c-arm-photon-electron-beam/300a062f/300a0679):
//     "All rotations are defined in a right-handed coordinate system, thus the direction of a
//     positive rotation is seen as clockwise when viewed in the positive direction of the axis
//     of rotation."
//   - Patient Support Angle (300A,0122): "orientation of IEC PATIENT SUPPORT (turntable)
//     coordinate system with respect to IEC FIXED REFERENCE coordinate system", about Z_s = Z_f
//     (up): a positive couch rotation is counter-clockwise seen from above. DICOM C.8.8.14.8
//     (https://dicom.nema.org/medical/dicom/current/output/chtml/part03/sect_C.8.8.14.8.html)
//     agrees: from 170 to 160 degrees counter-clockwise is 350 degrees, "note direction of
//     increasing table angle as defined by [IEC 61217]".
//   - The chain Rz(patient support) then X (pitch) then Y (roll) is also how SlicerRT builds the
//     IEC table top (EBATINCA/RadiotherapyTransformsIEC, vtkIECTransformLogic.cxx).
//
// Assumptions a physicist must confirm for the machine (see also couch_correction's
// patient_support_deg): the couch's scales are IEC 61217 (some linacs are set to a "Varian
// Standard" / IEC 601-2-1 scale, whose couch rotation runs the other way); table-top eccentric
// angle 0; the couch is level (pitch and roll 0) when imaged; the couch rotates about the
// isocentre. The translations are the patient's motion, not DICOM's Table Top Lateral,
// Longitudinal and Vertical Position (300A,012A), (300A,0129), (300A,0128), which pivot pitch
// and roll about the table top's origin rather than the isocentre (C.8.8.14.12: "the rotation
// point of the Pitch and Roll angles is typically not the isocenter").
#include <string>

#include "common/pose_error.hpp"
#include "drr/drr.h"

namespace drr::tools {

// What the couch can move: four = the three translations and the couch rotation (a standard
// couch); six = those and table-top pitch and roll (PerfectPitch, HexaPOD).
enum class CouchDof { four, six };

// "4dof" or "6dof"; throws std::invalid_argument naming both otherwise.
CouchDof couch_dof_from_name(const std::string &name);
const char *couch_dof_name(CouchDof dof);  // "4dof" or "6dof"
inline int couch_dof_count(CouchDof dof) { return dof == CouchDof::four ? 4 : 6; }

// The correction a couch makes, in the order it makes it (file header). Translations in mm along
// the IEC TABLE TOP axes of the couch as it stood when imaged (at patient support angle 0, the
// fixed axes: lateral = +X_f, longitudinal = +Y_f toward the gantry, vertical = +Z_f up), angles
// in degrees with IEC signs. A caller prints, for a 4-DoF couch, "couch: lat +2.10 mm, long
// -1.30, vert +0.40, rotation +1.20 deg; residual pitch 0.8 deg, roll -0.3 deg (4-DoF couch
// cannot correct)" (couch_summary does).
struct CouchCorrection {
    CouchDof dof = CouchDof::six;
    double patient_support_deg = 0.0;  // the couch's angle when imaged, that the axes are taken at
    double lateral_mm = 0.0, longitudinal_mm = 0.0, vertical_mm = 0.0;
    double rotation_deg = 0.0;  // patient support rotation about the vertical through the isocentre
    double pitch_deg = 0.0;     // table-top pitch the couch makes; 0 on a 4-DoF couch
    double roll_deg = 0.0;      // table-top roll the couch makes; 0 on a 4-DoF couch
    // What stays uncorrected: the pitch and roll a 4-DoF couch cannot make, about the table top's
    // axes after its rotation, through the point where S puts the plan's isocentre (the
    // isocentre itself when S's translation is zero); 0 on a 6-DoF couch.
    double residual_pitch_deg = 0.0, residual_roll_deg = 0.0;
};

// The couch motion that moves the patient found at `found` (P) to `start` (S), for a couch of
// `dof` degrees of freedom. patient_support_deg: the couch's Patient Support Angle when the
// radiographs were taken (0 unless the couch was turned for imaging): the table-top axes the
// translations and the pitch and roll are given in are the fixed axes turned by it about Z_f,
// and the decomposition is R_C = Rz(ps) Rz(theta) Rx(psi) Ry(phi) Rz(-ps).
// A 6-DoF couch makes theta, psi, phi; a 4-DoF one makes theta alone (the same theta: what it
// leaves is exactly the pitch psi and roll phi about its turned axes, reported as residuals)
// with the same translations, so the plan's isocentre point lands where S puts it either way.
// Throws std::invalid_argument for a non-finite pose value or angle.
CouchCorrection couch_correction(const drr_pose &found, const drr_pose &start, CouchDof dof,
                                 double patient_support_deg = 0.0);

// The correction a 4-DoF couch makes for the pose `found` of a registration that held rx and ry
// (couch_search_space), with the residual pitch and roll of `free`: the pose of a search of all six
// parameters from `found`, whose pitch and roll the couch cannot make (drr-register --couch 4dof).
// For six degrees of freedom `free` is not read. Throws as couch_correction.
CouchCorrection couch_correction(const drr_pose &found, const drr_pose &free, const drr_pose &start, CouchDof dof,
                                 double patient_support_deg = 0.0);

// Where the room point `room` (mm, fixed axes) of the patient is after the couch makes `c`:
// translated by c's translations, then turned about the isocentre by c's rotation, pitch and
// roll in the IEC order (residuals are not made). For checks and for showing a correction.
Point3 couch_moved(const CouchCorrection &c, const Point3 &room);

// The search space a registration may use for a couch of `dof` degrees of freedom: `scene` as
// it is for six; for four, rx and ry fixed at the start pose's (lo = hi = start: drr_register
// then searches rz and the translations only, whose correction is exactly a couch rotation and
// translations), the other parameters within the scene's bounds.
// Throws std::invalid_argument naming the parameter ("start pose rx_deg = 7 lies outside the
// search space [-5, 5]") when the start pose lies outside `scene`'s bounds or is not finite.
drr_search_space couch_search_space(const drr_search_space &scene, const drr_pose &start, CouchDof dof);

// The correction as a JSON member for drr-register's --json object (no braces around it):
//   "couch": {"dof": 4, "patient_support_deg": 0, "lateral_mm": 2.1, "longitudinal_mm": -1.3,
//             "vertical_mm": 0.4, "rotation_deg": 1.2, "pitch_deg": 0, "roll_deg": 0,
//             "residual_pitch_deg": 0.8, "residual_roll_deg": -0.3}
// dof: 4 or 6; the rest as CouchCorrection's fields (mm and degrees, IEC signs), 6 decimals.
std::string couch_json(const CouchCorrection &c);

// One line for people: "couch: lat +2.10 mm, long -1.30, vert +0.40, rotation +1.20 deg"
// followed, on a 6-DoF couch, by ", pitch -2.00, roll +0.50 deg", on a 4-DoF one by
// "; residual pitch 0.80 deg, roll -0.30 deg (4-DoF couch cannot correct)".
std::string couch_summary(const CouchCorrection &c);

}  // namespace drr::tools
