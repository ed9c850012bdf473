// SPDX-License-Identifier: Apache-2.0
#pragma once
// MetaImage (ITK MetaIO) CT volumes: ".mha" (header and data in one file) and ".mhd" (header) with
// a separate raw data file, in the dialect ITK and Plastimatch write.
//
// Supported: NDims = 3, one channel, MET_SHORT or MET_FLOAT voxels, little-endian, raw or
// zlib-compressed data, any orthonormal direction matrix (TransformMatrix: the voxel axes in the
// file's frame, one axis per three numbers, as ITK reads it). Anything else is refused with a FileError
// (io/file_error.hpp) whose message names the file and the key at fault.
#include <string>

#include "io/file_error.hpp"
#include "phantom/ct_volume.hpp"

namespace drr::io {

// Reads a .mha or .mhd volume.
// path: the header file. For .mhd, ElementDataFile names the data file, relative to the folder of
//       the header unless it is absolute. The extension is not checked: the header decides.
// Returns the volume with dims, spacing_mm (ElementSpacing, or ElementSize if that is absent),
// origin_mm (Offset, Origin or Position; 0 0 0 if none is given, as MetaIO does), direction
// (TransformMatrix, Rotation or Orientation, orthonormalised; identity if none) and the voxels in
// i16 (MET_SHORT) or f32 (MET_FLOAT), i fastest.
// Required keys: NDims, DimSize, ElementType, ElementSpacing or ElementSize, ElementDataFile
// (which must be the last key). Throws FileError for anything unsupported, missing, inconsistent or
// truncated.
ct::Volume read_metaimage(const std::string &path);

// Writes v as MetaImage in the form ITK and Plastimatch read.
// path: ends in ".mha" (header and data in one file, ElementDataFile = LOCAL) or ".mhd" (header;
//       the data goes beside it as <stem>.raw, or <stem>.zraw when compressed, as ITK names it).
// compress: zlib-compress the data (CompressedData = True, CompressedDataSize given).
// Throws FileError for another extension, an inconsistent volume (dims <= 0, a voxel vector whose
// size is not the voxel count, non-finite or non-positive spacing, non-finite origin) or a failed
// write.
void write_metaimage(const std::string &path, const ct::Volume &v, bool compress);

}  // namespace drr::io
