#pragma once
// The CT as the tools hand it to the firmware: read from a MetaImage file or a DICOM series, or
// made as the embedded default phantom, with voxels in the type drr.h takes, placed in the room
// by the patient setup.
#include <array>
#include <string>

#include "drr/drr.h"
#include "io/volume.hpp"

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
io::Matrix3 patient_to_room(PatientSetup setup);

// A CT ready for drr_set_volume(): owns the voxels that `volume` points to.
struct CtInput {
    io::Volume voxels;  // as the firmware reads them (int16 HU or float mu per mm), in the file's frame
    PatientSetup setup = PatientSetup::room;
    drr_volume volume{};      // in the CT frame of the firmware: the file's frame turned by the setup
    std::string description;  // where it came from, for messages

    // A point of the file's frame (an isocentre, say) in the firmware's CT frame.
    std::array<double, 3> in_ct_frame(const std::array<double, 3> &file_point) const;
    // The CT-frame point at fractional voxel index (i, j, k).
    std::array<double, 3> voxel_point(const std::array<double, 3> &index) const {
        return in_ct_frame(voxels.point_at(index));
    }
};

// Reads `path` (a MetaImage file, or a folder holding one DICOM CT series: io/dicom_series.hpp,
// always HU), or makes the default torso phantom (256^3 at 2 mm) when path is empty. int16 files
// in HU are passed as they are; float files and series in HU become int16 HU when every value is a
// whole number within int16 (no loss), else mu with mu_water; files in mu are used as mu (int16
// ones converted to float); a series with --units mu is refused.
// patient_setup: "HFS", "FFS", "HFP", "FFP", or "" when not stated: then a series' Patient
// Position, and the room frame for a MetaImage file or the phantom. A series that states another
// Patient Position than the one given, or none when none is given, is refused, and so is a setup
// for the phantom (it lies in the room's axes).
// Throws io::FileError for a file or series that cannot be read, or a NaN or infinite voxel;
// std::invalid_argument for an unknown setup name.
// mu_water_per_mm: 0 for the library default. air_threshold_hu: 0 for the library default.
CtInput load_ct(const std::string &path, Units units, double mu_water_per_mm, double air_threshold_hu,
                const std::string &patient_setup = "");

// Points a drr_volume at v's voxels, its origin and direction turned by `to_room`.
drr_volume describe(const io::Volume &v, const io::Matrix3 &to_room, double mu_water_per_mm, double air_threshold_hu);

}  // namespace drr::tools
