// SPDX-License-Identifier: Apache-2.0
// read_tiff_image (see tiff.hpp).
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <vector>

#include "drr/drr.h"
#include "io/tiff.hpp"
#include "io/tiff_file.hpp"

namespace drr::io {
namespace {

enum class Sample { f32, u16, u8 };

std::size_t sample_bytes(Sample s) { return s == Sample::f32 ? 4 : s == Sample::u16 ? 2 : 1; }

// Converts n samples starting at src (any alignment: libtiff's buffers promise none for us) to float.
void to_float(Sample s, const unsigned char *src, std::size_t n, float *dst) {
    switch (s) {
        case Sample::f32:
            std::memcpy(dst, src, n * sizeof(float));
            break;
        case Sample::u16:
            for (std::size_t i = 0; i < n; ++i) {
                std::uint16_t v;
                std::memcpy(&v, src + 2 * i, 2);
                dst[i] = float(v);
            }
            break;
        case Sample::u8:
            for (std::size_t i = 0; i < n; ++i) dst[i] = float(src[i]);
            break;
    }
}

Sample sample_kind(const detail::TiffFile &f) {
    TIFF *tif = f.get();
    std::uint16_t bits = 0, format = 0;
    TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bits);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &format);
    if (format == SAMPLEFORMAT_IEEEFP && bits == 32) return Sample::f32;
    if (format == SAMPLEFORMAT_UINT && bits == 16) return Sample::u16;
    if (format == SAMPLEFORMAT_UINT && bits == 8) return Sample::u8;
    const char *name = format == SAMPLEFORMAT_UINT     ? "unsigned"
                       : format == SAMPLEFORMAT_INT    ? "signed"
                       : format == SAMPLEFORMAT_IEEEFP ? "float"
                                                       : "other";
    f.fail(std::to_string(bits) + "-bit " + name +
           " samples not supported (only 32-bit float, 16-bit and 8-bit unsigned)");
}

void read_strips(const detail::TiffFile &f, Sample s, Image &img) {
    TIFF *tif = f.get();
    const tmsize_t line = TIFFScanlineSize(tif);
    const std::size_t row_values = std::size_t(img.cols);
    if (line <= 0 || std::size_t(line) < row_values * sample_bytes(s)) f.fail("bad TIFF scanline size");
    std::vector<unsigned char> buf(static_cast<std::size_t>(line));
    for (int r = 0; r < img.rows; ++r) {
        if (TIFFReadScanline(tif, buf.data(), std::uint32_t(r), 0) < 0) f.fail("cannot read TIFF row " + std::to_string(r));
        to_float(s, buf.data(), row_values, img.pixels.data() + std::size_t(r) * row_values);
    }
}

void read_tiles(const detail::TiffFile &f, Sample s, Image &img) {
    TIFF *tif = f.get();
    std::uint32_t tw = 0, th = 0;
    if (!TIFFGetField(tif, TIFFTAG_TILEWIDTH, &tw) || !TIFFGetField(tif, TIFFTAG_TILELENGTH, &th) || tw == 0 || th == 0)
        f.fail("bad TIFF tile size");
    const tmsize_t tile = TIFFTileSize(tif);
    if (tile <= 0 || std::uint64_t(tile) < std::uint64_t(tw) * th * sample_bytes(s)) f.fail("bad TIFF tile size");
    std::vector<unsigned char> buf(static_cast<std::size_t>(tile));
    const auto cols = std::uint32_t(img.cols), rows = std::uint32_t(img.rows);
    for (std::uint32_t y = 0; y < rows; y += th)
        for (std::uint32_t x = 0; x < cols; x += tw) {
            if (TIFFReadTile(tif, buf.data(), x, y, 0, 0) < 0)
                f.fail("cannot read TIFF tile at " + std::to_string(x) + ", " + std::to_string(y));
            // Tiles at the right and bottom edges stick out of the image: copy only what is inside.
            const std::uint32_t w = std::min(tw, cols - x), h = std::min(th, rows - y);
            for (std::uint32_t r = 0; r < h; ++r)
                to_float(s, buf.data() + std::size_t(r) * tw * sample_bytes(s), w,
                         img.pixels.data() + std::size_t(y + r) * cols + x);
        }
}

// Before the pixels are allocated: every strip (or tile) must lie inside the file, and uncompressed
// ones must hold all the bytes the image needs. A damaged or hostile header that claims a large
// image over a few bytes is refused here rather than after allocating what it claims.
void check_striles(const detail::TiffFile &f, const std::string &path, std::uint32_t cols, std::uint32_t rows) {
    TIFF *tif = f.get();
    std::error_code ec;
    const std::uint64_t file_bytes = std::filesystem::file_size(path, ec);
    if (ec) f.fail("cannot get the file size: " + ec.message());
    const bool tiled = TIFFIsTiled(tif) != 0;
    const std::string kind = tiled ? "tile" : "strip";
    const std::uint32_t count = TIFFNumberOfStrips(tif);
    if (count == 0) f.fail("TIFF without " + kind + "s");
    std::uint64_t held = 0;
    for (std::uint32_t k = 0; k < count; ++k) {
        const std::uint64_t at = TIFFGetStrileOffset(tif, k), bytes = TIFFGetStrileByteCount(tif, k);
        const std::string which = kind + " " + std::to_string(k);
        if (at >= file_bytes)
            f.fail(which + " starts at byte " + std::to_string(at) + ", past the end of the " +
                   std::to_string(file_bytes) + "-byte file");
        if (bytes > file_bytes - at)
            f.fail("truncated pixel data: " + which + " has " + std::to_string(bytes) + " bytes from byte " +
                   std::to_string(at) + ", the " + std::to_string(file_bytes) + "-byte file holds " +
                   std::to_string(file_bytes - at));
        held += bytes;
    }
    std::uint16_t compression = COMPRESSION_NONE;
    TIFFGetFieldDefaulted(tif, TIFFTAG_COMPRESSION, &compression);
    if (compression != COMPRESSION_NONE) return;  // how much a codec inflates is its own business
    const std::uint64_t needed =
        tiled ? std::uint64_t(TIFFTileSize64(tif)) * count : std::uint64_t(TIFFScanlineSize64(tif)) * rows;
    if (held < needed)
        f.fail("truncated pixel data: the " + kind + "s hold " + std::to_string(held) + " bytes, the " +
               std::to_string(cols) + " x " + std::to_string(rows) + " image needs " + std::to_string(needed));
}

}  // namespace

Image read_tiff_image(const std::string &path) {
    detail::TiffFile f(path, "r");
    TIFF *tif = f.get();

    std::uint32_t width = 0, height = 0;
    if (!TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &width) || !TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &height))
        f.fail("TIFF without image size");
    // No radiograph is larger than a detector: the bound also keeps a damaged header from asking
    // for gigabytes.
    if (width == 0 || height == 0 || width > DRR_MAX_DETECTOR_PIXELS || height > DRR_MAX_DETECTOR_PIXELS)
        f.fail("TIFF size " + std::to_string(width) + " x " + std::to_string(height) + " not supported (1 to " +
               std::to_string(DRR_MAX_DETECTOR_PIXELS) + " pixels a side, as a detector)");

    std::uint16_t spp = 1;
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
    if (spp != 1) f.fail("TIFF has " + std::to_string(spp) + " samples per pixel (channels), expected 1");
    std::uint16_t photometric = PHOTOMETRIC_MINISBLACK;
    if (TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photometric) && photometric != PHOTOMETRIC_MINISBLACK &&
        photometric != PHOTOMETRIC_MINISWHITE)
        f.fail("TIFF photometric interpretation " + std::to_string(photometric) +
               " (palette, colour, ...) not supported (only grey)");
    // Rows are returned top row first; a file that stores them in another order would come out
    // flipped, so it is refused rather than guessed at.
    std::uint16_t orientation = ORIENTATION_TOPLEFT;
    if (TIFFGetField(tif, TIFFTAG_ORIENTATION, &orientation) && orientation != ORIENTATION_TOPLEFT)
        f.fail("TIFF orientation " + std::to_string(orientation) + " not supported (only top-left)");
    const Sample s = sample_kind(f);
    check_striles(f, path, width, height);

    Image img;
    img.cols = int(width);
    img.rows = int(height);
    img.pixels.resize(std::size_t(width) * std::size_t(height));
    if (TIFFIsTiled(tif))
        read_tiles(f, s, img);
    else
        read_strips(f, s, img);
    return img;
}

}  // namespace drr::io
