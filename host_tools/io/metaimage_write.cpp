// SPDX-License-Identifier: Apache-2.0
// write_metaimage (see metaimage.hpp).
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "io/metaimage.hpp"
#include "io/metaimage_header.hpp"
#include "io/zstream.hpp"

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "drr_io writes voxels from memory as little-endian MetaImage data: add byte swapping for this host"
#endif

namespace drr::io {
namespace {

namespace fs = std::filesystem;

// The shortest decimal text that reads back as exactly x, so a round trip keeps spacing and origin
// bit for bit (Plastimatch prints 17 digits, which is exact too but longer).
std::string number(double x) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, x);
    return std::string(buf, r.ptr);
}

std::string triple(const std::array<double, 3> &a) { return number(a[0]) + " " + number(a[1]) + " " + number(a[2]); }

// The keys and their order are those of ITK's MetaImageIO (and so of Plastimatch), so that any
// MetaIO reader, including strict hand-written ones, takes the file.
std::string header_text(const ct::Volume &v, bool compressed, std::uint64_t compressed_bytes, const std::string &data_file) {
    std::string h;
    h += "ObjectType = Image\n";
    h += "NDims = 3\n";
    h += "BinaryData = True\n";
    h += "BinaryDataByteOrderMSB = False\n";
    h += compressed ? "CompressedData = True\n" : "CompressedData = False\n";
    if (compressed) h += "CompressedDataSize = " + std::to_string(compressed_bytes) + "\n";
    // One voxel axis per three numbers: the direction's columns (metaimage_header.cpp).
    const ct::Matrix3 &d = v.direction;
    h += "TransformMatrix = " + triple({d[0], d[3], d[6]}) + " " + triple({d[1], d[4], d[7]}) + " " +
         triple({d[2], d[5], d[8]}) + "\n";
    h += "Offset = " + triple(v.origin_mm) + "\n";
    h += "CenterOfRotation = 0 0 0\n";
    // ITK's label of its identity (LPS axes); it would be wrong for any other direction.
    if (v.direction == ct::identity_matrix) h += "AnatomicalOrientation = RAI\n";
    h += "ElementSpacing = " + triple(v.spacing_mm) + "\n";
    h += "DimSize = " + std::to_string(v.dims[0]) + " " + std::to_string(v.dims[1]) + " " + std::to_string(v.dims[2]) + "\n";
    h += std::string("ElementType = ") + detail::element_type_name(v.kind) + "\n";
    h += "ElementDataFile = " + data_file + "\n";
    return h;
}

void check_volume(const std::string &path, const ct::Volume &v) {
    for (int d : v.dims)
        if (d <= 0) throw FileError(path, "cannot write a volume with DimSize " + std::to_string(d));
    const std::size_t n = v.voxel_count();
    const std::size_t have = v.kind == ct::VoxelKind::i16 ? v.i16.size() : v.f32.size();
    if (have != n)
        throw FileError(path, "volume holds " + std::to_string(have) + " voxels, its dims call for " + std::to_string(n));
    for (double s : v.spacing_mm)
        if (!std::isfinite(s) || !(s > 0)) throw FileError(path, "cannot write ElementSpacing " + number(s));
    for (double o : v.origin_mm)
        if (!std::isfinite(o)) throw FileError(path, "cannot write Offset " + number(o));
}

// An output file that is removed again unless commit() is called, so that a failed write leaves
// no half-written file that a later read could take for a good one.
class OutFile {
public:
    OutFile(const std::string &error_path, fs::path file) : error_path_(error_path), file_(std::move(file)) {
        out_.open(file_, std::ios::binary | std::ios::trunc);
        if (!out_) throw FileError(error_path_, "cannot create " + file_.string() + ": " + std::strerror(errno));
    }
    OutFile(const OutFile &) = delete;
    OutFile &operator=(const OutFile &) = delete;
    ~OutFile() {
        if (committed_) return;
        out_.close();
        std::error_code ec;
        fs::remove(file_, ec);
    }

    void write(const void *data, std::size_t n) {
        out_.write(static_cast<const char *>(data), std::streamsize(n));
        if (!out_) throw FileError(error_path_, "cannot write " + file_.string() + " (disk full?)");
    }
    void commit() {
        out_.close();
        if (!out_) throw FileError(error_path_, "cannot write " + file_.string() + " (disk full?)");
        committed_ = true;
    }

private:
    const std::string &error_path_;
    fs::path file_;
    std::ofstream out_;
    bool committed_ = false;
};

std::string lower_extension(const std::string &path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

}  // namespace

void write_metaimage(const std::string &path, const ct::Volume &v, bool compress) {
    const std::string ext = lower_extension(path);
    if (ext != ".mha" && ext != ".mhd")
        throw FileError(path, "unknown MetaImage extension '" + ext + "' (expected .mha or .mhd)");
    check_volume(path, v);
    const auto *bytes = static_cast<const unsigned char *>(v.data());
    const std::size_t nbytes = v.voxel_count() * detail::voxel_bytes(v.kind);

    if (ext == ".mha") {
        OutFile out(path, path);
        if (compress) {
            // CompressedDataSize precedes the data in the header, so the compressed stream is
            // collected first. It is the only extra buffer, and usually far smaller than the voxels.
            std::vector<unsigned char> z;
            detail::deflate_to(bytes, nbytes, [&z](const unsigned char *p, std::size_t n) { z.insert(z.end(), p, p + n); },
                               path);
            const std::string h = header_text(v, true, z.size(), "LOCAL");
            out.write(h.data(), h.size());
            out.write(z.data(), z.size());
        } else {
            const std::string h = header_text(v, false, 0, "LOCAL");
            out.write(h.data(), h.size());
            out.write(bytes, nbytes);
        }
        out.commit();
        return;
    }

    // .mhd: the data file sits beside the header and is named relative to it. ITK calls a
    // compressed one .zraw.
    fs::path data_path = fs::path(path);
    data_path.replace_extension(compress ? ".zraw" : ".raw");
    OutFile data(path, data_path);
    std::uint64_t compressed_bytes = 0;
    if (compress)
        compressed_bytes = detail::deflate_to(
            bytes, nbytes, [&data](const unsigned char *p, std::size_t n) { data.write(p, n); }, path);
    else
        data.write(bytes, nbytes);
    OutFile header(path, path);
    const std::string h = header_text(v, compress, compressed_bytes, data_path.filename().string());
    header.write(h.data(), h.size());
    data.commit();
    header.commit();
}

}  // namespace drr::io
