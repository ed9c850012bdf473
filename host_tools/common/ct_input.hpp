#pragma once
// The CT as the tools hand it to the firmware: read from a MetaImage file or made as the
// embedded default phantom, with voxels in the type drr.h takes.
#include <string>

#include "drr/drr.h"
#include "io/volume.hpp"

namespace drr::tools {

enum class Units { hu, mu };  // what the file's voxels hold

// Parses "hu" or "mu"; throws std::invalid_argument otherwise.
Units units_from_name(const std::string &name);

// A CT ready for drr_set_volume(): owns the voxels that `volume` points to.
struct CtInput {
    io::Volume voxels;  // as the firmware reads them: int16 HU or float mu per mm
    drr_volume volume{};
    std::string description;  // where it came from, for messages
};

// Reads `path` (a MetaImage file, or a folder holding one DICOM CT series: io/dicom_series.hpp,
// always HU), or makes the default torso phantom (256^3 at 2 mm) when path is empty. int16 files
// in HU are passed as they are; float files and series in HU become int16 HU when every value is a
// whole number within int16 (no loss), else mu with mu_water; files in mu are used as mu (int16
// ones converted to float); a series with --units mu is refused.
// Throws io::FileError for a file or series that cannot be read, or a NaN or infinite voxel.
// mu_water_per_mm: 0 for the library default. air_threshold_hu: 0 for the library default.
CtInput load_ct(const std::string &path, Units units, double mu_water_per_mm, double air_threshold_hu);

// Points a drr_volume at v's voxels.
drr_volume describe(const io::Volume &v, double mu_water_per_mm, double air_threshold_hu);

}  // namespace drr::tools
