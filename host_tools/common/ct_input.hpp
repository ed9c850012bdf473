// SPDX-License-Identifier: Apache-2.0
#pragma once
// The CT as the tools hand it to the firmware: read from a MetaImage file or a DICOM series, or
// made as the embedded default phantom, with voxels in the type drr.h takes, placed in the room
// by the patient setup.
#include <array>
#include <string>
#include <vector>

#include "drr/drr.h"
#include "phantom/ct_volume.hpp"

namespace drr::tools {

enum class Units { hu, mu };  // what the file's voxels hold

// Parses "hu" or "mu"; throws std::invalid_argument otherwise.
Units units_from_name(const std::string &name);

// How the patient lies on the couch (DICOM Patient Position). It maps the patient frame of a CT
// file (DICOM's LPS: x to the patient's left, y posterior, z superior) to the room frame, the
// IEC 61217 fixed frame: x = X_f (to the right of one facing the gantry; the side of gantry 90's
// source), y = Y_f (along the couch, toward the gantry), z = Z_f (up). `room`: the file's frame is
// already the room's (what drr-phantom writes; a MetaImage whose setup nobody stated).
enum class PatientSetup { room, hfs, ffs, hfp, ffp };

// "HFS", "FFS", "HFP" or "FFP" (head or feet first, supine or prone); throws std::invalid_argument
// naming the four for anything else (decubitus setups, HFDL and the like, are not supported).
PatientSetup patient_setup_from_name(const std::string &name);
const char *patient_setup_name(PatientSetup setup);  // "HFS", ... or "room"

// The rotation from the patient frame to the room frame (columns: where L, P and S point).
ct::Matrix3 patient_to_room(PatientSetup setup);

// A CT ready for drr_set_volume(): owns the voxels and the calibration curve that `volume` points to.
struct CtInput {
    ct::Volume voxels;  // as the firmware reads them (int16 HU or float mu per mm), in the file's frame
    PatientSetup setup = PatientSetup::room;
    std::vector<drr_calibration_point> calibration;  // int16 HU through a curve: its points; else empty
    drr_volume volume{};      // in the CT frame of the firmware: the file's frame turned by the setup
    std::string description;  // where it came from, for messages

    // A point of the file's frame (an isocentre, say) in the firmware's CT frame.
    std::array<double, 3> in_ct_frame(const std::array<double, 3> &file_point) const;
    // The CT-frame point at fractional voxel index (i, j, k).
    std::array<double, 3> voxel_point(const std::array<double, 3> &index) const {
        return in_ct_frame(voxels.point_at(index));
    }
};

// What a tool asks for: which CT, what its voxels hold, how the patient lies.
struct CtRequest {
    std::string path;                                // MetaImage file or DICOM series folder; "": the default phantom
    Units units = Units::hu;                         // what the file's voxels hold
    double mu_water_per_mm = 0.0;                    // 0: the library default
    double air_threshold_hu = 0.0;                   // 0: the library default
    std::string patient_setup;                       // "HFS", "FFS", "HFP", "FFP" or "" (see load_ct)
    std::vector<drr_calibration_point> calibration;  // HU-to-mu curve; empty: the linear formula
};

// Reads request.path (a MetaImage file, or a folder holding one DICOM CT series:
// io/dicom_series.hpp, always HU), or makes the default torso phantom (256^3 at 2 mm) when it is
// empty. int16 files in HU are passed as they are; float files and series in HU become int16 HU
// when every value is a whole number within int16 (no loss), else mu by the linear formula with
// mu_water; files in mu are used as mu (int16 ones converted to float); a series with units mu is
// refused.
// patient_setup: "HFS", "FFS", "HFP", "FFP", or "" when not stated: then a series' Patient
// Position, and the room frame for a MetaImage file or the phantom. A series that states another
// Patient Position than the one given, or none when none is given, is refused, and so is a setup
// for the phantom (it lies in the room's axes).
// calibration: checked (check_calibration_curve); int16 HU voxels are then read through it by the
// firmware (drr_volume.calibration), and it refuses units mu, a mu of water and float HU that
// int16 cannot hold (as float mu they would be clipped by the linear formula's air threshold).
// A MetaImage file read without a setup says so in its description.
// Throws io::FileError for a file or series that cannot be read, or a NaN or infinite voxel;
// std::invalid_argument for an unknown setup name or a bad curve.
CtInput load_ct(const CtRequest &request);

// Checks a curve as drr_volume.calibration takes it, naming the point and the problem ("`where`:
// point 3 (HU 100): HU must increase from point to point"); throws std::invalid_argument.
void check_calibration_curve(const std::vector<drr_calibration_point> &curve, const std::string &where);

// Reads a calibration curve from a CSV file (io/calibration_csv.hpp) and checks it.
std::vector<drr_calibration_point> read_calibration_curve(const std::string &path);

// Points a drr_volume at v's voxels, its origin and direction turned by `to_room`.
drr_volume describe(const ct::Volume &v, const ct::Matrix3 &to_room, double mu_water_per_mm, double air_threshold_hu);

}  // namespace drr::tools
