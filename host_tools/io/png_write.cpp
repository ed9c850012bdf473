// SPDX-License-Identifier: Apache-2.0
// write_png_u8 (see preview.hpp).
#include <png.h>

#include <climits>
#include <cstring>

#include "io/preview.hpp"

namespace drr::io {

void write_png_u8(const std::string &path, const std::uint8_t *pixels, int cols, int rows) {
    if (cols <= 0 || rows <= 0 || !pixels)
        throw FileError(path, "cannot write a " + std::to_string(cols) + " x " + std::to_string(rows) + " PNG");
    // libpng's simplified API reports errors in image.message instead of through setjmp/longjmp,
    // which would jump over C++ destructors.
    png_image image;
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    image.width = png_uint_32(cols);
    image.height = png_uint_32(rows);
    image.format = PNG_FORMAT_GRAY;
    if (!png_image_write_to_file(&image, path.c_str(), 0, pixels, png_int_32(cols), nullptr)) {
        const std::string message = image.message;
        png_image_free(&image);
        throw FileError(path, "cannot write PNG (" + message + ")");
    }
    png_image_free(&image);
}

}  // namespace drr::io
