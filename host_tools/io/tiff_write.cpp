// SPDX-License-Identifier: Apache-2.0
// write_tiff_float and write_tiff_u16 (see tiff.hpp).
#include <climits>
#include <cstring>
#include <vector>

#include "io/tiff.hpp"
#include "io/tiff_file.hpp"

namespace drr::io {
namespace {

// Writes one grey sample per pixel of `bits` bits and libtiff `sample_format`.
void write_grey(const std::string &path, const void *pixels, int cols, int rows, int bits, int sample_format) {
    if (cols <= 0 || rows <= 0)
        throw FileError(path, "cannot write a " + std::to_string(cols) + " x " + std::to_string(rows) + " image");
    if (!pixels) throw FileError(path, "no pixels to write");
    const std::size_t row_bytes = std::size_t(cols) * std::size_t(bits / 8);

    // Classic TIFF addresses 4 GiB; BigTIFF ("w8") only when the image needs it, since some
    // readers do not know BigTIFF.
    const bool big = double(row_bytes) * double(rows) > 4.0e9;
    detail::TiffFile f(path, big ? "w8" : "w");
    TIFF *tif = f.get();
    const bool ok = TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, std::uint32_t(cols)) &&
                    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, std::uint32_t(rows)) &&
                    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1) &&
                    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, bits) &&
                    TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, sample_format) &&
                    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK) &&
                    TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG) &&
                    TIFFSetField(tif, TIFFTAG_ORIENTATION, ORIENTATION_TOPLEFT) &&
                    TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_NONE) &&
                    TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, TIFFDefaultStripSize(tif, 0));
    if (!ok) f.fail("cannot set TIFF tags");

    // TIFFWriteScanline takes a non-const buffer (codecs may work in place), so each row goes
    // through a scratch copy rather than casting away the caller's const.
    std::vector<unsigned char> row(row_bytes);
    const auto *src = static_cast<const unsigned char *>(pixels);
    for (int r = 0; r < rows; ++r) {
        std::memcpy(row.data(), src + std::size_t(r) * row_bytes, row_bytes);
        if (TIFFWriteScanline(tif, row.data(), std::uint32_t(r), 0) < 0)
            f.fail("cannot write TIFF row " + std::to_string(r));
    }
    f.close_written();
}

}  // namespace

void write_tiff_float(const std::string &path, const float *pixels, int cols, int rows) {
    write_grey(path, pixels, cols, rows, 32, SAMPLEFORMAT_IEEEFP);
}

void write_tiff_u16(const std::string &path, const std::uint16_t *pixels, int cols, int rows) {
    write_grey(path, pixels, cols, rows, 16, SAMPLEFORMAT_UINT);
}

}  // namespace drr::io
