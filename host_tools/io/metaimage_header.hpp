// SPDX-License-Identifier: Apache-2.0
#pragma once
// Internal to drr_io: the MetaImage header, read from a stream and checked, as read_metaimage
// needs it. Not part of the public interface (include io/metaimage.hpp instead).
#include <array>
#include <cstddef>
#include <cstdint>
#include <istream>
#include <optional>
#include <string>
#include <string_view>

#include "phantom/ct_volume.hpp"

namespace drr::io::detail {

struct MetaHeader {
    std::array<int, 3> dims{0, 0, 0};          // DimSize, each > 0
    std::array<double, 3> spacing_mm{1, 1, 1};  // ElementSpacing (or ElementSize), finite, > 0
    std::array<double, 3> origin_mm{0, 0, 0};   // Offset / Origin / Position, finite
    ct::Matrix3 direction = ct::identity_matrix;        // TransformMatrix / Rotation / Orientation, orthonormalised
    ct::VoxelKind kind = ct::VoxelKind::i16;            // MET_SHORT or MET_FLOAT
    std::size_t voxel_count = 0;                // product of dims, overflow-checked
    std::size_t data_bytes = 0;                 // voxel_count times the voxel size, overflow-checked
    bool compressed = false;                    // CompressedData
    std::optional<std::uint64_t> compressed_bytes;  // CompressedDataSize, when given
    bool local = false;                         // ElementDataFile = LOCAL: data follows the header
    std::string data_file;                      // otherwise the ElementDataFile value as written
    // The data file's line is the header file's last and has no newline: a .mhd written that way,
    // or a header cut inside that line (then data_file is only the start of the name).
    bool data_file_unterminated = false;
};

// Reads "Key = Value" lines from `in` up to and including the ElementDataFile line and checks them.
// in: positioned at the start of the header file (opened in binary mode). On return it stands on
//     the first byte after the ElementDataFile line, where LOCAL data starts.
// path: the header file's name, for error messages.
// Returns the checked header. Throws FileError for a malformed line, a key given twice, a missing
// required key, or a value that is unsupported or out of range (see io/metaimage.hpp).
MetaHeader read_metaimage_header(std::istream &in, const std::string &path);

// text as an error message may show it: at most max_chars characters (then "..."), every byte
// outside printable ASCII (a NUL would end the message early, a control character garble it)
// shown as '?'.
std::string printable(std::string_view text, std::size_t max_chars = 80);

// The number of bytes of one voxel of `kind` in the file (2 for MET_SHORT, 4 for MET_FLOAT).
std::size_t voxel_bytes(ct::VoxelKind kind);

// "MET_SHORT" or "MET_FLOAT".
const char *element_type_name(ct::VoxelKind kind);

}  // namespace drr::io::detail
