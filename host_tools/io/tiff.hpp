// SPDX-License-Identifier: Apache-2.0
#pragma once
// Single-channel TIFF images: DRRs as 32-bit float line integrals, previews as 16-bit grey.
// Pixels are row-major, row 0 first (the top row of the picture), column 0 leftmost.
// Errors are FileError (io/file_error.hpp) carrying libtiff's own message; libtiff prints nothing.
#include <cstdint>
#include <string>
#include <vector>

#include "io/file_error.hpp"

namespace drr::io {

// Writes cols x rows IEEE 32-bit floats (one sample per pixel, min-is-black, uncompressed, strips
// of about 8 KiB) to path.
// pixels: cols * rows values, row-major, row 0 first. cols, rows > 0.
// Throws FileError if the sizes are invalid or libtiff cannot create or write the file.
void write_tiff_float(const std::string &path, const float *pixels, int cols, int rows);

// Writes cols x rows unsigned 16-bit grey pixels (min-is-black, uncompressed) to path.
// pixels: cols * rows values, row-major, row 0 first. cols, rows > 0.
// Throws FileError as write_tiff_float does.
void write_tiff_u16(const std::string &path, const std::uint16_t *pixels, int cols, int rows);

struct Image {
    int cols = 0, rows = 0;
    std::vector<float> pixels;  // cols * rows, row-major, row 0 first
};

// Reads the first image of a single-channel TIFF whose samples are 32-bit IEEE float, 16-bit
// unsigned or 8-bit unsigned, stored in strips or tiles, with any compression libtiff was built
// with. Integer samples are converted to float with their values unchanged (no scaling); a
// min-is-white image is returned as stored.
// Throws FileError for a missing or damaged file, more than one sample per pixel, a palette or
// colour image, another sample format, a side of 0 or above DRR_MAX_DETECTOR_PIXELS (no detector
// is larger), or strips or tiles that the file's size cannot hold (checked before allocating).
Image read_tiff_image(const std::string &path);

}  // namespace drr::io
