// SPDX-License-Identifier: Apache-2.0
// read_metaimage (see metaimage.hpp): header, then the voxels from the same file or the data file.
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "io/metaimage.hpp"
#include "io/metaimage_header.hpp"
#include "io/zstream.hpp"

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "drr_io reads little-endian MetaImage voxels straight into memory: add byte swapping for this host"
#endif

namespace drr::io {
namespace {

namespace fs = std::filesystem;

// deflate never shrinks data by more than 1032:1. A stream much shorter than out_bytes / 1032 is
// certainly truncated, and refusing it up front avoids allocating what DimSize claims (which a
// damaged header can make huge) before finding that out.
constexpr std::uint64_t max_deflate_ratio = 1032;
constexpr std::uint64_t deflate_overhead = 1024;  // wrapper and block headers, generously

// what: "" for the header file itself (the message already names it), else e.g. "data file".
// missing_hint: added to the message when the file does not exist.
[[noreturn]] void fail_open(const std::string &path, const std::string &what, const fs::path &file,
                            const std::string &missing_hint = "") {
    const int err = errno;
    // The data file's name comes from the header, which may hold any byte.
    const std::string name =
        what.empty() ? std::string("file") : what + " " + detail::printable(file.string(), std::string::npos);
    std::error_code ec;
    if (!fs::exists(file, ec)) throw FileError(path, name + " does not exist" + missing_hint);
    if (fs::is_directory(file, ec)) throw FileError(path, name + " is a folder");
    throw FileError(path, "cannot open " + name + ": " + std::strerror(err));
}

std::uint64_t size_of(const std::string &path, const fs::path &file) {
    std::error_code ec;
    const auto n = fs::file_size(file, ec);
    if (ec) throw FileError(path, "cannot get the size of " + file.string() + ": " + ec.message());
    return n;
}

// Nothing but white space may follow ElementDataFile in a .mhd header: MetaIO stops reading there,
// so any key after it would be silently lost.
void check_header_ends(std::istream &in, const std::string &path) {
    char c = 0;
    for (std::size_t n = 0; n < 4096 && in.get(c); ++n)
        if (!std::isspace(static_cast<unsigned char>(c)))
            throw FileError(path, "text after ElementDataFile (it must be the last header key)");
}

}  // namespace

ct::Volume read_metaimage(const std::string &path) {
    std::error_code ec;
    // An ifstream opens a folder without complaint on Linux and then reads nothing.
    if (fs::is_directory(path, ec)) fail_open(path, "", path);
    std::ifstream header(path, std::ios::binary);
    if (!header) fail_open(path, "", path);
    const detail::MetaHeader h = detail::read_metaimage_header(header, path);

    // The voxels come from the rest of the header file (LOCAL) or from the data file, whose name is
    // relative to the header's folder, as MetaIO resolves it.
    std::ifstream data_file;
    std::istream *data = &header;
    std::uint64_t available = 0;
    if (h.local) {
        const auto start = header.tellg();
        if (start < 0) throw FileError(path, "cannot tell where the data starts");
        const std::uint64_t total = size_of(path, path);
        available = total - std::uint64_t(start);
    } else {
        check_header_ends(header, path);
        fs::path file(h.data_file);
        if (file.is_relative()) file = fs::path(path).parent_path() / file;
        // A header cut inside its last line leaves only the start of the data file's name.
        const std::string hint = h.data_file_unterminated
                                     ? " (the header ends inside the ElementDataFile line, without a newline:"
                                       " is it truncated?)"
                                     : "";
        if (fs::is_directory(file, ec)) fail_open(path, "data file", file);
        data_file.open(file, std::ios::binary);
        if (!data_file) fail_open(path, "data file", file, hint);
        available = size_of(path, file);
        data = &data_file;
    }

    const std::string what = std::string(detail::element_type_name(h.kind)) + " voxels " +
                             std::to_string(h.dims[0]) + " x " + std::to_string(h.dims[1]) + " x " +
                             std::to_string(h.dims[2]);
    std::uint64_t in_bytes = available;
    if (!h.compressed) {
        if (available < h.data_bytes)
            throw FileError(path, "truncated data (too little data): " + std::to_string(available) +
                                      " bytes, expected " + std::to_string(h.data_bytes) + " for " + what);
        if (available > h.data_bytes)
            throw FileError(path, "too much data: " + std::to_string(available) + " bytes, expected " +
                                      std::to_string(h.data_bytes) + " for " + what);
    } else {
        if (h.compressed_bytes) {
            if (available < *h.compressed_bytes)
                throw FileError(path, "truncated compressed data: " + std::to_string(available) +
                                          " bytes, CompressedDataSize says " + std::to_string(*h.compressed_bytes));
            if (available > *h.compressed_bytes)
                throw FileError(path, "too much data: " + std::to_string(available) +
                                          " bytes, CompressedDataSize says " + std::to_string(*h.compressed_bytes));
        }
        if (in_bytes == 0) throw FileError(path, "truncated compressed data: no bytes after the header");
        if (h.data_bytes / max_deflate_ratio > in_bytes + deflate_overhead)
            throw FileError(path, "truncated compressed data: " + std::to_string(in_bytes) +
                                      " bytes cannot hold the " + std::to_string(h.data_bytes) + " bytes of " + what);
    }

    ct::Volume v;
    v.dims = h.dims;
    v.spacing_mm = h.spacing_mm;
    v.origin_mm = h.origin_mm;
    v.direction = h.direction;
    v.kind = h.kind;
    unsigned char *dst = nullptr;
    // Read or inflate straight into the volume's own storage: no second full-size buffer.
    if (h.kind == ct::VoxelKind::i16) {
        v.i16.resize(h.voxel_count);
        dst = reinterpret_cast<unsigned char *>(v.i16.data());
    } else {
        v.f32.resize(h.voxel_count);
        dst = reinterpret_cast<unsigned char *>(v.f32.data());
    }
    if (h.compressed) {
        detail::inflate_exact(*data, in_bytes, dst, h.data_bytes, path);
    } else {
        data->read(reinterpret_cast<char *>(dst), std::streamsize(h.data_bytes));
        if (std::uint64_t(data->gcount()) != h.data_bytes)
            throw FileError(path, "truncated data: read failed after " + std::to_string(data->gcount()) + " of " +
                                      std::to_string(h.data_bytes) + " bytes");
    }
    return v;
}

}  // namespace drr::io
