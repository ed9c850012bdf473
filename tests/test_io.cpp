// SPDX-License-Identifier: Apache-2.0
// Host file formats: MetaImage volumes (as ITK and Plastimatch write them), TIFF images, previews.
#include <doctest/doctest.h>

#include <png.h>
#include <sys/resource.h>
#include <tiffio.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "io/metaimage.hpp"
#include "io/preview.hpp"
#include "io/tiff.hpp"
#include "temp_dir.hpp"

using namespace drr::io;
using namespace drr::ct;
using drr::test::TempDir;
namespace fs = std::filesystem;

namespace {

void write_file(const std::string &path, const std::string &bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    REQUIRE(out.good());
}

std::string read_file(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

template <typename T>
std::string bytes_of(const std::vector<T> &v) {
    return std::string(reinterpret_cast<const char *>(v.data()), v.size() * sizeof(T));
}

std::string zlib_compress(const std::string &raw) {
    uLongf n = compressBound(uLong(raw.size()));
    std::string out(n, '\0');
    REQUIRE(compress2(reinterpret_cast<Bytef *>(out.data()), &n, reinterpret_cast<const Bytef *>(raw.data()),
                      uLong(raw.size()), 6) == Z_OK);
    out.resize(n);
    return out;
}

std::string gzip_compress(const std::string &raw) {
    z_stream zs{};
    REQUIRE(deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) == Z_OK);
    std::string out(deflateBound(&zs, uLong(raw.size())) + 64, '\0');
    zs.next_in = reinterpret_cast<Bytef *>(const_cast<char *>(raw.data()));
    zs.avail_in = uInt(raw.size());
    zs.next_out = reinterpret_cast<Bytef *>(out.data());
    zs.avail_out = uInt(out.size());
    REQUIRE(deflate(&zs, Z_FINISH) == Z_STREAM_END);
    out.resize(zs.total_out);
    deflateEnd(&zs);
    return out;
}

// The message of the FileError that f throws, or a note saying what happened instead.
std::string error_of(const std::function<void()> &f) {
    try {
        f();
    } catch (const FileError &e) {
        return e.what();
    } catch (const std::exception &e) {
        return std::string("not a FileError: ") + e.what();
    }
    return "no exception";
}

// Reading path must fail with a FileError that names the file and contains `word`.
void check_refused(const std::string &path, const std::string &word) {
    const std::string msg = error_of([&] { read_metaimage(path); });
    INFO("file: ", path, "\nexpected word: ", word, "\nmessage: ", msg);
    CHECK(msg.find(word) != std::string::npos);
    CHECK(msg.find(fs::path(path).filename().string()) != std::string::npos);
}

// The header Plastimatch 1.9.4 writes ("plastimatch synth ... --output x.mha"), line for line,
// for a 4 x 3 x 2 float volume.
const std::string pm_header =
    "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\nCompressedData = False\n"
    "TransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = -255 -255 -255\nCenterOfRotation = 0 0 0\n"
    "AnatomicalOrientation = RAI\nElementSpacing = 2 2 2\nDimSize = 4 3 2\nElementType = MET_FLOAT\n"
    "ElementDataFile = LOCAL\n";

// header with the line of `key` replaced by `line` (removed if line is empty), or with `line`
// inserted before ElementDataFile if there is no such key.
std::string edit(const std::string &header, const std::string &key, const std::string &line) {
    const std::string add = line.empty() ? "" : line + "\n";
    const auto at = header.find(key + " = ");
    if (at == std::string::npos || (at != 0 && header[at - 1] != '\n')) {
        const auto edf = header.find("ElementDataFile");
        return header.substr(0, edf) + add + header.substr(edf);
    }
    const auto end = header.find('\n', at);
    return header.substr(0, at) + add + header.substr(end + 1);
}

std::vector<float> float_ramp(std::size_t n) {
    std::vector<float> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = 0.5f * float(i) - 3.0f;
    return v;
}

Volume test_volume(VoxelKind kind, std::array<int, 3> dims) {
    Volume v;
    v.dims = dims;
    v.spacing_mm = {0.9765625, 1.25, 2.5000000000000004};  // the last is not a short decimal
    v.origin_mm = {-249.51171875, -0.0, 123.456789012345678};
    v.kind = kind;
    const std::size_t n = v.voxel_count();
    std::mt19937 rng(42);
    if (kind == VoxelKind::i16) {
        v.i16.resize(n);
        std::uniform_int_distribution<int> d(-32768, 32767);
        for (auto &x : v.i16) x = std::int16_t(d(rng));
        v.i16[0] = -32768;
        v.i16[n - 1] = 32767;
    } else {
        v.f32.resize(n);
        std::normal_distribution<float> d(0.0f, 1000.0f);
        for (auto &x : v.f32) x = d(rng);
        v.f32[0] = -0.0f;
        v.f32[1] = std::numeric_limits<float>::denorm_min();
        v.f32[2] = std::numeric_limits<float>::max();
        v.f32[3] = std::numeric_limits<float>::infinity();
        v.f32[4] = std::numeric_limits<float>::quiet_NaN();
    }
    return v;
}

void check_same(const Volume &a, const Volume &b) {
    CHECK(a.dims == b.dims);
    // Spacing and origin must come back bit for bit (== would also take -0 for 0).
    CHECK(std::memcmp(a.spacing_mm.data(), b.spacing_mm.data(), sizeof a.spacing_mm) == 0);
    CHECK(std::memcmp(a.origin_mm.data(), b.origin_mm.data(), sizeof a.origin_mm) == 0);
    for (std::size_t e = 0; e < 9; ++e) CHECK(a.direction[e] == doctest::Approx(b.direction[e]).epsilon(1e-15));
    REQUIRE(a.kind == b.kind);
    if (a.kind == VoxelKind::i16) {
        REQUIRE(a.i16.size() == b.i16.size());
        CHECK(b.f32.empty());
        CHECK(std::memcmp(a.i16.data(), b.i16.data(), a.i16.size() * 2) == 0);
    } else {
        REQUIRE(a.f32.size() == b.f32.size());
        CHECK(b.i16.empty());
        CHECK(std::memcmp(a.f32.data(), b.f32.data(), a.f32.size() * 4) == 0);
    }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// MetaImage: round trips

TEST_CASE("MetaImage: short and float, raw and compressed, .mha and .mhd round trip bit for bit") {
    TempDir tmp("mha_round_trip");
    for (VoxelKind kind : {VoxelKind::i16, VoxelKind::f32})
        for (bool compress : {false, true})
            for (const char *ext : {".mha", ".mhd"}) {
                const std::string name = std::string(kind == VoxelKind::i16 ? "short" : "float") +
                                         (compress ? "_z" : "_raw") + ext;
                CAPTURE(name);
                const Volume v = test_volume(kind, {7, 5, 3});
                const std::string path = tmp.file(name);
                write_metaimage(path, v, compress);
                check_same(v, read_metaimage(path));

                const std::string header = read_file(path);
                CHECK(header.rfind("ObjectType = Image\nNDims = 3\nBinaryData = True\n", 0) == 0);
                CHECK(header.find(compress ? "CompressedData = True\nCompressedDataSize = "
                                           : "CompressedData = False\nTransformMatrix") != std::string::npos);
                CHECK(header.find(kind == VoxelKind::i16 ? "ElementType = MET_SHORT\n" : "ElementType = MET_FLOAT\n") !=
                      std::string::npos);
                if (std::string(ext) == ".mhd") {
                    const std::string data = fs::path(name).replace_extension(compress ? ".zraw" : ".raw").string();
                    CHECK(header.find("ElementDataFile = " + data + "\n") != std::string::npos);
                    CHECK(fs::exists(tmp.file(data)));
                    if (!compress) CHECK(fs::file_size(tmp.file(data)) == v.voxel_count() * (kind == VoxelKind::i16 ? 2 : 4));
                } else {
                    CHECK(header.find("ElementDataFile = LOCAL\n") != std::string::npos);
                }
            }
}

TEST_CASE("MetaImage: a direction is written as TransformMatrix, one axis per three numbers, and read back") {
    TempDir tmp("mha_direction");
    Volume v = test_volume(VoxelKind::i16, {7, 5, 3});
    const double c = std::cos(0.3), s = std::sin(0.3);
    v.direction = {c, 0, s, 0, -1, 0, s, 0, -c};  // columns (c, 0, s), (0, -1, 0), (s, 0, -c): orthonormal
    write_metaimage(tmp.file("d.mha"), v, false);
    const std::string header = read_file(tmp.file("d.mha"));
    CHECK(header.find("TransformMatrix = " + std::to_string(c).substr(0, 6)) != std::string::npos);
    CHECK(header.find("AnatomicalOrientation") == std::string::npos);  // RAI labels only the identity
    check_same(v, read_metaimage(tmp.file("d.mha")));
}

TEST_CASE("MetaImage: the header written is the one Plastimatch writes, key for key") {
    TempDir tmp("mha_header_text");
    Volume v;
    v.dims = {4, 3, 2};
    v.spacing_mm = {2, 2, 2};
    v.origin_mm = {-255, -255, -255};
    v.kind = VoxelKind::f32;
    v.f32 = float_ramp(24);
    write_metaimage(tmp.file("a.mha"), v, false);
    CHECK(read_file(tmp.file("a.mha")) == pm_header + bytes_of(v.f32));
}

TEST_CASE("MetaImage: volumes larger than the 1 MiB zlib chunk round trip compressed") {
    TempDir tmp("mha_large");
    for (VoxelKind kind : {VoxelKind::i16, VoxelKind::f32}) {
        // Random voxels barely compress, so the stream spans several input chunks.
        const Volume v = test_volume(kind, {96, 80, 70});
        for (const char *name : {"big.mha", "big.mhd"}) {
            CAPTURE(name);
            write_metaimage(tmp.file(name), v, true);
            check_same(v, read_metaimage(tmp.file(name)));
        }
    }
}

TEST_CASE("MetaImage: writing refuses bad extensions and inconsistent volumes") {
    TempDir tmp("mha_write_refusals");
    const Volume good = test_volume(VoxelKind::i16, {3, 2, 2});
    CHECK(error_of([&] { write_metaimage(tmp.file("a.nii"), good, false); }).find("extension") != std::string::npos);
    CHECK(error_of([&] { write_metaimage(tmp.file("no/such/folder/a.mha"), good, false); }).find("cannot create") !=
          std::string::npos);
    Volume v = good;
    v.i16.pop_back();
    CHECK(error_of([&] { write_metaimage(tmp.file("a.mha"), v, false); }).find("voxels") != std::string::npos);
    v = good;
    v.kind = VoxelKind::f32;  // f32 is empty
    CHECK(error_of([&] { write_metaimage(tmp.file("a.mha"), v, false); }).find("voxels") != std::string::npos);
    v = good;
    v.dims[1] = 0;
    CHECK(error_of([&] { write_metaimage(tmp.file("a.mha"), v, false); }).find("DimSize") != std::string::npos);
    v = good;
    v.spacing_mm[2] = 0;
    CHECK(error_of([&] { write_metaimage(tmp.file("a.mha"), v, false); }).find("ElementSpacing") != std::string::npos);
    v = good;
    v.origin_mm[0] = std::nan("");
    CHECK(error_of([&] { write_metaimage(tmp.file("a.mha"), v, false); }).find("Offset") != std::string::npos);
    CHECK_FALSE(fs::exists(tmp.file("a.mha")));
    // .MHA in capitals is still MetaImage.
    write_metaimage(tmp.file("A.MHA"), good, false);
    check_same(good, read_metaimage(tmp.file("A.MHA")));
}

// ---------------------------------------------------------------------------------------------
// MetaImage: reading what others write

TEST_CASE("MetaImage: reads Plastimatch's .mha text form") {
    TempDir tmp("mha_plastimatch");
    const std::vector<float> voxels = float_ramp(24);
    write_file(tmp.file("pm.mha"), pm_header + bytes_of(voxels));
    const Volume v = read_metaimage(tmp.file("pm.mha"));
    CHECK(v.dims == std::array<int, 3>{4, 3, 2});
    CHECK(v.spacing_mm == std::array<double, 3>{2, 2, 2});
    CHECK(v.origin_mm == std::array<double, 3>{-255, -255, -255});
    REQUIRE(v.kind == VoxelKind::f32);
    CHECK(v.f32 == voxels);
    // Voxel (i, j, k) is at i + 4 * (j + 3 * k): i fastest.
    CHECK(v.f32[1 + 4 * (2 + 3 * 1)] == voxels[21]);

    // "plastimatch convert" (through ITK) adds ITK_* keys between ElementSpacing and DimSize, and
    // prints floats with 17 digits.
    const std::vector<std::int16_t> shorts{-1000, -1000, 0, 40, 1200, 3071, -32768, 32767, 1, 2, 3, 4,
                                           5,     6,     7, 8, 9,    10,   11,     12,    13, 14, 15, 16};
    std::string h = edit(pm_header, "ElementType", "ElementType = MET_SHORT");
    h = edit(h, "ElementSpacing", "ElementSpacing = 125 166.66667175292969 250");
    h = edit(h, "Offset", "Offset = -187.5 -166.66667175292969 -125");
    h = edit(h, "DimSize",
             "ITK_InputFilterName = MetaImageIO\nITK_original_direction = 1 0 0 0 1 0 0 0 1\n"
             "ITK_original_spacing = 166.667 250 250\nDimSize = 4 3 2");
    h = edit(h, "ElementDataFile", "ElementDataFile = s3.raw");
    write_file(tmp.file("s3.mhd"), h);
    write_file(tmp.file("s3.raw"), bytes_of(shorts));
    const Volume s = read_metaimage(tmp.file("s3.mhd"));
    REQUIRE(s.kind == VoxelKind::i16);
    CHECK(s.i16 == shorts);
    CHECK(s.spacing_mm == std::array<double, 3>{125, 166.66667175292969, 250});
    CHECK(s.origin_mm == std::array<double, 3>{-187.5, -166.66667175292969, -125});
}

TEST_CASE("MetaImage: reads compressed data as ITK writes it, with or without CompressedDataSize") {
    TempDir tmp("mha_compressed");
    const std::vector<float> voxels = float_ramp(24);
    const std::string z = zlib_compress(bytes_of(voxels));
    const std::string h = edit(pm_header, "CompressedData", "CompressedData = True\nCompressedDataSize = " +
                                                                std::to_string(z.size()));
    write_file(tmp.file("z.mha"), h + z);
    CHECK(read_metaimage(tmp.file("z.mha")).f32 == voxels);

    write_file(tmp.file("nosize.mha"), edit(pm_header, "CompressedData", "CompressedData = True") + z);
    CHECK(read_metaimage(tmp.file("nosize.mha")).f32 == voxels);

    // A gzip wrapper, which MetaIO's reader also takes.
    write_file(tmp.file("gz.mha"), edit(pm_header, "CompressedData", "CompressedData = True") + gzip_compress(bytes_of(voxels)));
    CHECK(read_metaimage(tmp.file("gz.mha")).f32 == voxels);

    // ITK's .mhd + .zraw.
    write_file(tmp.file("z.mhd"), edit(h, "ElementDataFile", "ElementDataFile = z.zraw"));
    write_file(tmp.file("z.zraw"), z);
    CHECK(read_metaimage(tmp.file("z.mhd")).f32 == voxels);
}

TEST_CASE("MetaImage: header variants MetaIO accepts") {
    TempDir tmp("mha_variants");
    const std::vector<float> voxels = float_ramp(24);
    const std::string data = bytes_of(voxels);
    int count = 0;
    auto reads = [&](const std::string &header) {
        const std::string path = tmp.file("v" + std::to_string(++count) + ".mha");
        write_file(path, header + data);
        Volume v;
        const std::string msg = error_of([&] { v = read_metaimage(path); });
        INFO("header:\n", header, "message: ", msg);
        CHECK(msg == "no exception");
        CHECK(v.f32 == voxels);
        return v;
    };

    // CRLF line ends, extra blanks and tabs.
    std::string crlf;
    for (char c : pm_header) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    reads(crlf);
    reads(edit(pm_header, "DimSize", "  DimSize\t=   4  3\t2   "));
    // Origin and Position are synonyms of Offset; agreeing duplicates are fine.
    CHECK(reads(edit(pm_header, "Offset", "Origin = 1 2 3")).origin_mm == std::array<double, 3>{1, 2, 3});
    CHECK(reads(edit(pm_header, "Offset", "Position = 1 2 3.5")).origin_mm == std::array<double, 3>{1, 2, 3.5});
    reads(edit(pm_header, "Origin", "Origin = -255 -255 -255"));
    // No origin at all: MetaIO's default 0 0 0.
    CHECK(reads(edit(pm_header, "Offset", "")).origin_mm == std::array<double, 3>{0, 0, 0});
    // ElementSize stands in for a missing ElementSpacing; ElementSpacing wins if both are given.
    CHECK(reads(edit(pm_header, "ElementSpacing", "ElementSize = 1.5 2 3")).spacing_mm == std::array<double, 3>{1.5, 2, 3});
    CHECK(reads(edit(pm_header, "ElementSize", "ElementSize = 9 9 9")).spacing_mm == std::array<double, 3>{2, 2, 2});
    // Identity to rounding, and its synonyms; none is the identity.
    const drr::ct::Matrix3 identity = drr::ct::identity_matrix;
    CHECK(reads(edit(pm_header, "TransformMatrix", "TransformMatrix = 1 0 0 0 0.99999999999999989 1e-9 0 0 1.0000001"))
              .direction == identity);
    reads(edit(pm_header, "TransformMatrix", "Orientation = 1 0 0 0 1 0 0 0 1"));
    reads(edit(pm_header, "Rotation", "Rotation = 1 0 0 0 1 0 0 0 1"));
    CHECK(reads(edit(pm_header, "TransformMatrix", "")).direction == identity);
    // Any other orthonormal direction: three numbers per voxel axis (ITK's order), so the first
    // three are the i axis: here i along y, j along x (a mirror, determinant -1).
    CHECK(reads(edit(pm_header, "TransformMatrix", "TransformMatrix = 0 1 0 1 0 0 0 0 1")).direction ==
          drr::ct::Matrix3{0, 1, 0, 1, 0, 0, 0, 0, 1});
    CHECK(reads(edit(pm_header, "TransformMatrix", "Rotation = 0 0 1 1 0 0 0 1 0")).direction ==
          drr::ct::Matrix3{0, 1, 0, 0, 0, 1, 1, 0, 0});
    CHECK(reads(edit(pm_header, "TransformMatrix", "TransformMatrix = 1 0 0 0 1 0 0 0 -1")).direction ==
          drr::ct::Matrix3{1, 0, 0, 0, 1, 0, 0, 0, -1});
    // Rounded cosines (printed with 4 digits) are made orthonormal.
    const drr::ct::Matrix3 d =
        reads(edit(pm_header, "TransformMatrix", "Orientation = 0.8944 -0.4472 0 0.4472 0.8944 0 0 0 1")).direction;
    CHECK(d[0] == doctest::Approx(0.8944).epsilon(1e-4));
    CHECK(d[3] == doctest::Approx(-0.4472).epsilon(1e-4));
    for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q) {
            const double dot = d[p] * d[q] + d[3 + p] * d[3 + q] + d[6 + p] * d[6 + q];
            CHECK(std::abs(dot - (p == q ? 1.0 : 0.0)) < 1e-15);
        }
    // Optional keys with harmless values, and keys we do not know.
    reads(edit(pm_header, "HeaderSize", "HeaderSize = 0"));
    reads(edit(pm_header, "ElementNumberOfChannels", "ElementNumberOfChannels = 1"));
    reads(edit(pm_header, "ElementByteOrderMSB", "ElementByteOrderMSB = False"));
    reads(edit(pm_header, "BinaryDataByteOrderMSB", "BinaryDataByteOrderMSB = false"));
    reads(edit(pm_header, "AnatomicalOrientation", "AnatomicalOrientation = LPS"));
    reads(edit(pm_header, "Comment", "Comment = a = b\nElementMin = 0\nElementMax = 1\nName = x"));
    reads(edit(pm_header, "ObjectType", ""));
    reads(edit(pm_header, "ElementDataFile", "ElementDataFile = local"));
}

TEST_CASE("MetaImage: .mhd data file names are relative to the header's folder, or absolute") {
    TempDir tmp("mhd_paths");
    const std::vector<float> voxels = float_ramp(24);
    fs::create_directories(tmp.dir / "hdr");
    fs::create_directories(tmp.dir / "hdr" / "data");
    write_file((tmp.dir / "hdr" / "data" / "ct.raw").string(), bytes_of(voxels));
    write_file((tmp.dir / "hdr" / "rel.mhd").string(), edit(pm_header, "ElementDataFile", "ElementDataFile = data/ct.raw"));
    CHECK(read_metaimage((tmp.dir / "hdr" / "rel.mhd").string()).f32 == voxels);
    write_file(tmp.file("abs.mhd"),
               edit(pm_header, "ElementDataFile", "ElementDataFile = " + (tmp.dir / "hdr" / "data" / "ct.raw").string()));
    CHECK(read_metaimage(tmp.file("abs.mhd")).f32 == voxels);
    // A hand-written .mhd may lack the final newline.
    std::string no_newline = edit(pm_header, "ElementDataFile", "ElementDataFile = hdr/data/ct.raw");
    no_newline.pop_back();
    write_file(tmp.file("nonl.mhd"), no_newline);
    CHECK(read_file(tmp.file("nonl.mhd")).back() == 'w');
    CHECK(read_metaimage(tmp.file("nonl.mhd")).f32 == voxels);
}

// ---------------------------------------------------------------------------------------------
// MetaImage: refusals

TEST_CASE("MetaImage: unsupported or invalid header values are refused, naming the key") {
    TempDir tmp("mha_header_refusals");
    const std::string data = bytes_of(float_ramp(24));
    struct Case {
        const char *key, *line, *word;
    };
    const Case cases[] = {
        {"ElementType", "ElementType = MET_USHORT", "ElementType MET_USHORT not supported"},
        {"ElementType", "ElementType = MET_UCHAR", "MET_UCHAR"},
        {"ElementType", "ElementType = MET_DOUBLE", "MET_DOUBLE"},
        {"NDims", "NDims = 2", "NDims = 2 not supported"},
        {"NDims", "NDims = 4", "NDims"},
        {"DimSize", "DimSize = 4 3", "DimSize has 2 values, expected 3"},
        {"DimSize", "DimSize = 4 3 2 1", "DimSize has 4 values"},
        {"DimSize", "DimSize = 4 0 2", "DimSize value 0 is not positive"},
        {"DimSize", "DimSize = 4 -3 2", "DimSize value -3 is not positive"},
        {"DimSize", "DimSize = 4 x 2", "DimSize value 'x' is not an integer"},
        {"DimSize", "DimSize = 4 3.5 2", "not an integer"},
        {"DimSize", "DimSize = 2000000000 2000000000 2000000000", "overflows"},
        {"DimSize", "DimSize = 4 3 3000000000", "too large"},
        {"ElementNumberOfChannels", "ElementNumberOfChannels = 3", "ElementNumberOfChannels = 3 not supported"},
        {"BinaryDataByteOrderMSB", "BinaryDataByteOrderMSB = True", "BinaryDataByteOrderMSB = True (big-endian"},
        {"ElementByteOrderMSB", "ElementByteOrderMSB = True", "ElementByteOrderMSB"},
        {"BinaryDataByteOrderMSB", "BinaryDataByteOrderMSB = Maybe", "is not True or False"},
        {"TransformMatrix", "TransformMatrix = 1 0 0 0 1 0 0 0 1.001", "voxel axes are not unit and orthogonal"},
        {"TransformMatrix", "TransformMatrix = 1 0 0 0.01 1 0 0 0 1", "not unit and orthogonal"},
        {"TransformMatrix", "TransformMatrix = 0 0 0 0 1 0 0 0 1", "not unit and orthogonal"},
        {"TransformMatrix", "TransformMatrix = 1 0 0 0 1 0 0 0 nan", "TransformMatrix value 'nan' is not finite"},
        {"TransformMatrix", "TransformMatrix = 1 0 0", "TransformMatrix has 3 values, expected 9"},
        {"TransformMatrix", "TransformMatrix = 1 0 0 0 1 0 0 0 1\nRotation = 0 1 0 1 0 0 0 0 1",
         "TransformMatrix and Rotation disagree"},
        {"Rotation", "Rotation = 1 0 0 0 0 1 0 1 2", "Rotation = 1 0 0 0 0 1 0 1 2: the voxel axes"},
        {"HeaderSize", "HeaderSize = -1", "HeaderSize = -1"},
        {"HeaderSize", "HeaderSize = 16", "HeaderSize = 16 not supported"},
        {"ElementSpacing", "ElementSpacing = 0 2 2", "ElementSpacing value 0 is not positive"},
        {"ElementSpacing", "ElementSpacing = 2 -2 2", "ElementSpacing value -2 is not positive"},
        {"ElementSpacing", "ElementSpacing = 2 nan 2", "ElementSpacing value 'nan' is not finite"},
        {"ElementSpacing", "ElementSpacing = 2 inf 2", "not finite"},
        {"ElementSpacing", "ElementSpacing = 2 2", "ElementSpacing has 2 values"},
        {"ElementSpacing", "ElementSpacing = 2 two 2", "ElementSpacing value 'two' is not a number"},
        {"ElementSpacing", "ElementSize = 2 0 2", "ElementSize value 0 is not positive"},
        {"Offset", "Offset = 0 nan 0", "Offset value 'nan' is not finite"},
        {"Offset", "Offset = 0 -inf 0", "Offset value '-inf' is not finite"},
        {"Origin", "Origin = 1 2 3", "Offset and Origin disagree"},
        {"Origin", "Origin = 0 nan 0", "Origin value 'nan' is not finite"},
        {"Position", "Position = inf 0 0", "Position value 'inf' is not finite"},
        {"Offset", "Offset = 1e999 0 0", "Offset value '1e999' is out of range"},
        {"ElementSpacing", "ElementSpacing = 2 1e999 2", "ElementSpacing value '1e999' is out of range"},
        {"CompressedData", "CompressedData = True\nCompressedDataSize = 0", "CompressedDataSize = 0 must be positive"},
        {"CompressedData", "CompressedData = True\nCompressedDataSize = -5",
         "CompressedDataSize = -5 must be positive"},
        {"CompressedData", "CompressedData = True\nCompressedDataSize = abc",
         "CompressedDataSize value 'abc' is not an integer"},
        // Checked when given, as the other optional keys, even where the data are not compressed.
        {"CompressedData", "CompressedData = False\nCompressedDataSize = abc",
         "CompressedDataSize value 'abc' is not an integer"},
        {"DimSize", "", "missing DimSize"},
        {"DimSize", "dimsize = 4 3 2", "missing DimSize"},  // keys are case-sensitive, as in MetaIO
        {"ElementType", "", "missing ElementType"},
        {"NDims", "", "missing NDims"},
        {"ElementSpacing", "", "missing ElementSpacing"},
        {"ObjectType", "ObjectType = Mesh", "ObjectType Mesh not supported"},
        {"BinaryData", "BinaryData = False", "BinaryData = False"},
        {"CompressedData", "CompressedData = Maybe", "CompressedData value 'Maybe' is not True or False"},
        {"ElementDataFile", "ElementDataFile = LIST", "LIST"},
        {"ElementDataFile", "ElementDataFile = slice%03d.raw 1 10 1", "pattern"},
        {"ElementDataFile", "", "missing ElementDataFile"},
        {"ElementDataFile", "ElementDataFile = ", "ElementDataFile is empty"},
        {"DimSize", "DimSize = 4 3 2\nDimSize = 4 3 2", "DimSize given twice"},
        {"Comment", "this line has no equals sign", "malformed header line"},
        {"Comment", "= 5", "malformed header line"},
    };
    int i = 0;
    for (const Case &c : cases) {
        const std::string path = tmp.file("bad" + std::to_string(++i) + ".mha");
        // Without ElementDataFile the voxels would be read as more header lines.
        const bool header_only = std::string(c.key) == "ElementDataFile" && !*c.line;
        write_file(path, edit(pm_header, c.key, c.line) + (header_only ? "" : data));
        check_refused(path, c.word);
    }
}

TEST_CASE("MetaImage: too little, too much, or missing data is refused") {
    TempDir tmp("mha_data_refusals");
    const std::string data = bytes_of(float_ramp(24));

    write_file(tmp.file("short.mha"), pm_header + data.substr(0, 95));
    check_refused(tmp.file("short.mha"), "truncated data");
    write_file(tmp.file("long.mha"), pm_header + data + "x");
    check_refused(tmp.file("long.mha"), "too much data");
    write_file(tmp.file("cut_header.mha"), pm_header.substr(0, 150));
    check_refused(tmp.file("cut_header.mha"), "truncated header");
    write_file(tmp.file("no_data.mha"), pm_header);
    check_refused(tmp.file("no_data.mha"), "truncated data");
    write_file(tmp.file("empty.mha"), "");
    check_refused(tmp.file("empty.mha"), "missing ElementDataFile");
    write_file(tmp.file("binary.mha"), std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16));
    check_refused(tmp.file("binary.mha"), "malformed header line");
    check_refused(tmp.file("nothere.mha"), "does not exist");
    check_refused(tmp.dir.string(), "is a folder");

    const std::string mhd = edit(pm_header, "ElementDataFile", "ElementDataFile = ct.raw");
    write_file(tmp.file("noraw.mhd"), mhd);
    check_refused(tmp.file("noraw.mhd"), "does not exist");
    fs::create_directories(tmp.dir / "folder.raw");
    write_file(tmp.file("folder.mhd"), edit(pm_header, "ElementDataFile", "ElementDataFile = folder.raw"));
    check_refused(tmp.file("folder.mhd"), "folder.mhd: data file " + tmp.file("folder.raw") + " is a folder");
    CHECK(error_of([&] { read_metaimage(tmp.file("noraw.mhd")); }).find("truncated") == std::string::npos);
    // A header cut inside its ElementDataFile line names the start of a file: the message says the
    // header may be cut (a whole .mhd without a final newline reads, see "relative to the header's
    // folder" above).
    write_file(tmp.file("cutname.mhd"), mhd.substr(0, mhd.size() - 3));
    check_refused(tmp.file("cutname.mhd"),
                  "cutname.mhd: data file " + tmp.file("ct.r") +
                      " does not exist (the header ends inside the ElementDataFile line, without a newline: is it "
                      "truncated?)");
    write_file(tmp.file("cutlocal.mha"), pm_header.substr(0, pm_header.size() - 3));
    check_refused(tmp.file("cutlocal.mha"),
                  "cutlocal.mha: data file " + tmp.file("LOC") + " does not exist (the header ends inside");
    // A NUL or control byte in a value is shown as '?', not the end of the message.
    const std::string nul(1, '\0');
    write_file(tmp.file("nul.mha"), edit(pm_header, "ElementType", "ElementType = MET_" + nul + "SHORT\x1b") + data);
    check_refused(tmp.file("nul.mha"), "nul.mha: ElementType MET_?SHORT? not supported (only MET_SHORT and MET_FLOAT)");
    write_file(tmp.file("nulname.mhd"), edit(pm_header, "ElementDataFile", "ElementDataFile = ct" + nul + ".raw"));
    check_refused(tmp.file("nulname.mhd"), "nulname.mhd: data file " + tmp.file("ct?.raw") + " does not exist");
    write_file(tmp.file("ct.raw"), data.substr(0, 90));
    write_file(tmp.file("shortraw.mhd"), mhd);
    check_refused(tmp.file("shortraw.mhd"), "truncated data");
    write_file(tmp.file("ct.raw"), data + data);
    check_refused(tmp.file("shortraw.mhd"), "too much data");
    write_file(tmp.file("ct.raw"), data);
    write_file(tmp.file("keyafter.mhd"), mhd + "DimSize = 4 3 2\n");
    check_refused(tmp.file("keyafter.mhd"), "must be the last header key");
    write_file(tmp.file("blankafter.mhd"), mhd + "\n\n");
    CHECK(read_metaimage(tmp.file("blankafter.mhd")).f32 == float_ramp(24));
}

TEST_CASE("MetaImage: damaged compressed data is refused") {
    TempDir tmp("mha_zlib_refusals");
    const std::string data = bytes_of(float_ramp(24));
    const std::string z = zlib_compress(data);
    const std::string h = edit(pm_header, "CompressedData", "CompressedData = True");
    auto sized = [&](std::size_t n) {
        return edit(pm_header, "CompressedData", "CompressedData = True\nCompressedDataSize = " + std::to_string(n));
    };

    write_file(tmp.file("cut.mha"), h + z.substr(0, z.size() - 6));
    check_refused(tmp.file("cut.mha"), "truncated compressed data");
    write_file(tmp.file("cutsized.mha"), sized(z.size()) + z.substr(0, z.size() - 6));
    check_refused(tmp.file("cutsized.mha"), "truncated compressed data");
    write_file(tmp.file("longsized.mha"), sized(z.size()) + z + "xyz");
    check_refused(tmp.file("longsized.mha"), "too much data");
    write_file(tmp.file("trailing.mha"), h + z + "xyz");
    check_refused(tmp.file("trailing.mha"), "too much data: 3 bytes follow the end of the compressed stream");
    write_file(tmp.file("none.mha"), h);
    check_refused(tmp.file("none.mha"), "truncated compressed data");
    write_file(tmp.file("garbage.mha"), h + "this is not a zlib stream at all");
    check_refused(tmp.file("garbage.mha"), "corrupt compressed data");
    std::string flipped = z;
    flipped[flipped.size() - 2] = char(flipped[flipped.size() - 2] ^ 0x55);  // in the Adler-32 check value
    write_file(tmp.file("flipped.mha"), h + flipped);
    check_refused(tmp.file("flipped.mha"), "corrupt compressed data");
    write_file(tmp.file("few.mha"), h + zlib_compress(data.substr(0, 92)));
    check_refused(tmp.file("few.mha"), "too little data");
    write_file(tmp.file("many.mha"), h + zlib_compress(data + "abcd"));
    check_refused(tmp.file("many.mha"), "too much data");
    // A stream far too short for what DimSize claims is refused before allocating it.
    write_file(tmp.file("huge.mha"), edit(h, "DimSize", "DimSize = 2000 2000 2000") + z);
    check_refused(tmp.file("huge.mha"), "truncated compressed data");
}

// ---------------------------------------------------------------------------------------------
// TIFF

namespace {

// Writes a single-channel (or spp-channel) test TIFF with libtiff directly, in strips or tiles.
void write_raw_tiff(const std::string &path, int cols, int rows, int bits, int format, int spp, const void *pixels,
                    int tile = 0, int compression = COMPRESSION_NONE) {
    TIFF *tif = TIFFOpen(path.c_str(), "w");
    REQUIRE(tif);
    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, std::uint32_t(cols));
    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, std::uint32_t(rows));
    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, spp);
    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, bits);
    TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, format);
    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, spp == 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK);
    TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(tif, TIFFTAG_COMPRESSION, compression);
    const std::size_t px = std::size_t(bits / 8) * std::size_t(spp);
    const auto *src = static_cast<const unsigned char *>(pixels);
    if (tile) {
        TIFFSetField(tif, TIFFTAG_TILEWIDTH, std::uint32_t(tile));
        TIFFSetField(tif, TIFFTAG_TILELENGTH, std::uint32_t(tile));
        std::vector<unsigned char> buf(std::size_t(tile) * std::size_t(tile) * px);
        for (int y = 0; y < rows; y += tile)
            for (int x = 0; x < cols; x += tile) {
                std::fill(buf.begin(), buf.end(), 0);
                for (int r = 0; r < tile && y + r < rows; ++r)
                    for (int c = 0; c < tile && x + c < cols; ++c)
                        std::memcpy(&buf[(std::size_t(r) * tile + c) * px], src + (std::size_t(y + r) * cols + x + c) * px, px);
                REQUIRE(TIFFWriteTile(tif, buf.data(), std::uint32_t(x), std::uint32_t(y), 0, 0) >= 0);
            }
    } else {
        TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, 2);
        std::vector<unsigned char> row(std::size_t(cols) * px);
        for (int r = 0; r < rows; ++r) {
            std::memcpy(row.data(), src + std::size_t(r) * cols * px, row.size());
            REQUIRE(TIFFWriteScanline(tif, row.data(), std::uint32_t(r), 0) >= 0);
        }
    }
    TIFFClose(tif);
}

std::string tiff_error(const std::string &path) {
    return error_of([&] { read_tiff_image(path); });
}

// Sends stderr to a file from construction to end(), which returns what was printed: libtiff's
// default handlers would print there, the project's must not.
class StderrCapture {
public:
    explicit StderrCapture(const std::string &path) : path_(path) {
        std::fflush(stderr);
        saved_ = ::dup(2);
        file_ = std::fopen(path.c_str(), "w");
        REQUIRE(file_);
        ::dup2(::fileno(file_), 2);
    }
    ~StderrCapture() { restore(); }
    std::string end() {
        restore();
        return read_file(path_);
    }

private:
    void restore() {
        if (!file_) return;
        std::fflush(stderr);
        ::dup2(saved_, 2);
        ::close(saved_);
        std::fclose(file_);
        file_ = nullptr;
    }
    std::string path_;
    int saved_ = -1;
    std::FILE *file_ = nullptr;
};

// The bytes of a little-endian classic TIFF, for cutting and patching: the position of the value
// field of `tag` in the first directory (the test fails if there is none).
std::uint32_t get_u32(const std::string &b, std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, b.data() + at, 4);
    return v;
}
void put_u16(std::string &b, std::size_t at, std::uint16_t v) { std::memcpy(&b[at], &v, 2); }
void put_u32(std::string &b, std::size_t at, std::uint32_t v) { std::memcpy(&b[at], &v, 4); }
std::size_t ifd_at(const std::string &b) {
    REQUIRE(b.size() >= 8);
    REQUIRE(b.substr(0, 4) == std::string("II*\0", 4));
    return get_u32(b, 4);
}
std::size_t ifd_entries(const std::string &b) {
    std::uint16_t n = 0;
    std::memcpy(&n, b.data() + ifd_at(b), 2);
    return n;
}
std::size_t tag_value_at(const std::string &b, std::uint16_t tag) {
    const std::size_t ifd = ifd_at(b);
    for (std::size_t e = 0; e < ifd_entries(b); ++e) {
        std::uint16_t t = 0;
        std::memcpy(&t, b.data() + ifd + 2 + 12 * e, 2);
        if (t == tag) return ifd + 2 + 12 * e + 8;
    }
    FAIL("no tag ", tag, " in the TIFF directory");
    return 0;
}
// b with the SHORT value of `tag` set to v.
std::string with_short(std::string b, std::uint16_t tag, std::uint16_t v) {
    put_u16(b, tag_value_at(b, tag), v);
    return b;
}
// b with the value of `tag` made a LONG (type 4) of value v.
std::string with_long(std::string b, std::uint16_t tag, std::uint32_t v) {
    const std::size_t at = tag_value_at(b, tag);
    put_u16(b, at - 6, 4);
    put_u32(b, at, v);
    return b;
}

}  // namespace

TEST_CASE("TIFF: float images round trip bit for bit, row 0 first") {
    TempDir tmp("tiff_float");
    const int cols = 7, rows = 5;
    std::vector<float> px(cols * rows);
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) px[std::size_t(r * cols + c)] = float(r) * 100.0f + float(c) + 0.125f;
    px[3] = -0.0f;
    px[4] = std::numeric_limits<float>::denorm_min();
    px[5] = std::numeric_limits<float>::infinity();
    px[6] = std::numeric_limits<float>::quiet_NaN();
    px[7] = 1.0f / 3.0f;
    write_tiff_float(tmp.file("drr.tif"), px.data(), cols, rows);
    const Image img = read_tiff_image(tmp.file("drr.tif"));
    CHECK(img.cols == cols);
    CHECK(img.rows == rows);
    REQUIRE(img.pixels.size() == px.size());
    CHECK(std::memcmp(img.pixels.data(), px.data(), px.size() * sizeof(float)) == 0);
    CHECK(img.pixels[std::size_t(4 * cols + 6)] == 406.125f);  // bottom right

    // The tags other readers rely on.
    TIFF *tif = TIFFOpen(tmp.file("drr.tif").c_str(), "r");
    REQUIRE(tif);
    std::uint16_t bits = 0, format = 0, spp = 0, photometric = 0;
    TIFFGetField(tif, TIFFTAG_BITSPERSAMPLE, &bits);
    TIFFGetField(tif, TIFFTAG_SAMPLEFORMAT, &format);
    TIFFGetField(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
    TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photometric);
    TIFFClose(tif);
    CHECK(bits == 32);
    CHECK(format == SAMPLEFORMAT_IEEEFP);
    CHECK(spp == 1);
    CHECK(photometric == PHOTOMETRIC_MINISBLACK);

    // A bigger image spans several strips.
    std::vector<float> big(640 * 480);
    for (std::size_t i = 0; i < big.size(); ++i) big[i] = float(i) * 0.25f;
    write_tiff_float(tmp.file("big.tiff"), big.data(), 640, 480);
    CHECK(read_tiff_image(tmp.file("big.tiff")).pixels == big);
}

TEST_CASE("TIFF: 16-bit images written are read back as their values") {
    TempDir tmp("tiff_u16");
    const int cols = 6, rows = 4;
    std::vector<std::uint16_t> px(cols * rows);
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = std::uint16_t(i * 2731);
    px[0] = 65535;
    write_tiff_u16(tmp.file("p.tif"), px.data(), cols, rows);
    const Image img = read_tiff_image(tmp.file("p.tif"));
    CHECK(img.cols == cols);
    CHECK(img.rows == rows);
    REQUIRE(img.pixels.size() == px.size());
    for (std::size_t i = 0; i < px.size(); ++i) CHECK(img.pixels[i] == float(px[i]));
}

TEST_CASE("TIFF: reads 8-bit, tiled and deflate-compressed images") {
    TempDir tmp("tiff_variants");
    const int cols = 37, rows = 21;  // not a multiple of the 16-pixel tiles
    std::vector<std::uint8_t> u8(cols * rows);
    std::vector<std::uint16_t> u16(cols * rows);
    std::vector<float> f(cols * rows);
    for (std::size_t i = 0; i < f.size(); ++i) {
        u8[i] = std::uint8_t(i * 7);
        u16[i] = std::uint16_t(i * 97);
        f[i] = float(i) * 0.01f - 1.0f;
    }
    auto as_float = [](const auto &v) { return std::vector<float>(v.begin(), v.end()); };

    write_raw_tiff(tmp.file("u8.tif"), cols, rows, 8, SAMPLEFORMAT_UINT, 1, u8.data());
    CHECK(read_tiff_image(tmp.file("u8.tif")).pixels == as_float(u8));
    write_raw_tiff(tmp.file("u8t.tif"), cols, rows, 8, SAMPLEFORMAT_UINT, 1, u8.data(), 16);
    CHECK(read_tiff_image(tmp.file("u8t.tif")).pixels == as_float(u8));
    write_raw_tiff(tmp.file("u16t.tif"), cols, rows, 16, SAMPLEFORMAT_UINT, 1, u16.data(), 16);
    CHECK(read_tiff_image(tmp.file("u16t.tif")).pixels == as_float(u16));
    write_raw_tiff(tmp.file("ft.tif"), cols, rows, 32, SAMPLEFORMAT_IEEEFP, 1, f.data(), 16);
    const Image ft = read_tiff_image(tmp.file("ft.tif"));
    CHECK(ft.cols == cols);
    CHECK(ft.rows == rows);
    CHECK(ft.pixels == f);
    write_raw_tiff(tmp.file("fz.tif"), cols, rows, 32, SAMPLEFORMAT_IEEEFP, 1, f.data(), 0, COMPRESSION_ADOBE_DEFLATE);
    CHECK(read_tiff_image(tmp.file("fz.tif")).pixels == f);
}

TEST_CASE("TIFF: other formats are refused with a clear message, and libtiff prints nothing") {
    TempDir tmp("tiff_refusals");
    const int cols = 4, rows = 3;
    std::vector<std::uint8_t> rgb(cols * rows * 3, 100);
    std::vector<std::int16_t> s16(cols * rows, -5);
    std::vector<std::uint32_t> u32(cols * rows, 5);
    write_raw_tiff(tmp.file("rgb.tif"), cols, rows, 8, SAMPLEFORMAT_UINT, 3, rgb.data());
    write_raw_tiff(tmp.file("s16.tif"), cols, rows, 16, SAMPLEFORMAT_INT, 1, s16.data());
    write_raw_tiff(tmp.file("u32.tif"), cols, rows, 32, SAMPLEFORMAT_UINT, 1, u32.data());
    write_file(tmp.file("text.tif"), "this is not a TIFF file, just some text\n");

    StderrCapture capture(tmp.file("stderr.txt"));
    const std::string rgb_msg = tiff_error(tmp.file("rgb.tif"));
    const std::string s16_msg = tiff_error(tmp.file("s16.tif"));
    const std::string u32_msg = tiff_error(tmp.file("u32.tif"));
    const std::string text_msg = tiff_error(tmp.file("text.tif"));
    const std::string missing_msg = tiff_error(tmp.file("missing.tif"));
    const std::string write_msg = error_of([&] {
        const float one = 1;
        write_tiff_float(tmp.file("no/such/folder/x.tif"), &one, 1, 1);
    });
    const std::string printed = capture.end();

    CHECK(rgb_msg.find("rgb.tif: TIFF has 3 samples per pixel (channels), expected 1") != std::string::npos);
    CHECK(s16_msg.find("16-bit signed samples not supported") != std::string::npos);
    CHECK(u32_msg.find("32-bit unsigned samples not supported") != std::string::npos);
    CHECK(text_msg.find("text.tif: cannot open TIFF (") != std::string::npos);
    CHECK(missing_msg.find("missing.tif: cannot open TIFF (") != std::string::npos);
    CHECK(write_msg.find("x.tif: cannot create TIFF") != std::string::npos);
    INFO(text_msg, "\n", missing_msg, "\n", write_msg);
    CHECK(printed == "");

    const float one = 1;
    CHECK(error_of([&] { write_tiff_float(tmp.file("zero.tif"), &one, 0, 1); }).find("0 x 1") != std::string::npos);
}

TEST_CASE("TIFF: cut, patched and oversized files are refused naming the file and the problem, libtiff silent") {
    TempDir tmp("tiff_damaged");
    // The project's own writer: 4 x 3 floats, one uncompressed strip of 48 bytes after the 8-byte
    // header, then the directory (every value fits in its entry).
    const std::vector<float> px(12, 1.5f);
    write_tiff_float(tmp.file("good.tif"), px.data(), 4, 3);
    const std::string good = read_file(tmp.file("good.tif"));
    REQUIRE(get_u32(good, tag_value_at(good, TIFFTAG_STRIPOFFSETS)) == 8);
    REQUIRE(get_u32(good, tag_value_at(good, TIFFTAG_STRIPBYTECOUNTS)) == 48);
    REQUIRE(ifd_at(good) == 56);
    const std::size_t ifd_bytes = 2 + 12 * ifd_entries(good) + 4;
    REQUIRE(good.size() == 56 + ifd_bytes);

    // The same file with the directory first and the pixels after it (read as the original), then
    // cut 28 bytes short.
    std::string front = good.substr(0, 8) + good.substr(56, ifd_bytes) + good.substr(8, 48);
    put_u32(front, 4, 8);
    put_u32(front, tag_value_at(front, TIFFTAG_STRIPOFFSETS), std::uint32_t(8 + ifd_bytes));
    put_u32(front, 8 + ifd_bytes - 4, 0);  // no next directory
    write_file(tmp.file("front.tif"), front);
    CHECK(read_tiff_image(tmp.file("front.tif")).pixels == px);
    front.resize(front.size() - 28);
    std::string version = good;
    version[2] = 41;
    // A real palette image (with its colour map), written by libtiff.
    {
        TIFF *tif = TIFFOpen(tmp.file("palette.tif").c_str(), "w");
        REQUIRE(tif);
        TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, 4u);
        TIFFSetField(tif, TIFFTAG_IMAGELENGTH, 3u);
        TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
        TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 8);
        TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_PALETTE);
        std::vector<std::uint16_t> map(256, 1000);
        TIFFSetField(tif, TIFFTAG_COLORMAP, map.data(), map.data(), map.data());
        std::vector<std::uint8_t> row(4, 7);
        for (std::uint32_t r = 0; r < 3; ++r) REQUIRE(TIFFWriteScanline(tif, row.data(), r, 0) >= 0);
        TIFFClose(tif);
    }
    struct Case {
        std::string name, bytes, message;
    };
    const Case cases[] = {
        {"cut_header.tif", good.substr(0, 5),
         "cut_header.tif: cannot open TIFF (" + tmp.file("cut_header.tif") + ": Cannot read TIFF header)"},
        {"cut_ifd.tif", good.substr(0, 56 + 2 + 12 * 5),
         "cut_ifd.tif: cannot open TIFF (TIFFFetchDirectory: Can not read TIFF directory"},
        {"cut_pixels.tif", front,
         "cut_pixels.tif: truncated pixel data: strip 0 has 48 bytes from byte " + std::to_string(8 + ifd_bytes) +
             ", the " + std::to_string(front.size()) + "-byte file holds 20"},
        {"zero_width.tif", with_short(good, TIFFTAG_IMAGEWIDTH, 0),
         "zero_width.tif: cannot open TIFF (TIFFScanlineSize64: Computed scanline size is zero)"},
        {"zero_height.tif", with_short(good, TIFFTAG_IMAGELENGTH, 0),
         "zero_height.tif: cannot open TIFF (TIFFReadDirectory: Cannot handle zero number of strips)"},
        {"offset.tif", with_long(good, TIFFTAG_STRIPOFFSETS, 1000),
         "offset.tif: strip 0 starts at byte 1000, past the end of the " + std::to_string(good.size()) + "-byte file"},
        {"version.tif", version,
         "version.tif: cannot open TIFF (" + tmp.file("version.tif") +
             ": Not a TIFF file, bad version number 41 (0x29))"},
        {"palette.tif", read_file(tmp.file("palette.tif")),
         "palette.tif: TIFF photometric interpretation 3 (palette, colour, ...) not supported"},
        {"orientation.tif", with_short(good, TIFFTAG_ORIENTATION, ORIENTATION_BOTLEFT),
         "orientation.tif: TIFF orientation 4 not supported (only top-left)"},
        // Sizes: larger than a detector side (16384 pixels) is refused before anything else; a size
        // the strips cannot hold is refused before the pixels are allocated.
        {"wide.tif", with_long(good, TIFFTAG_IMAGEWIDTH, 16385),
         "wide.tif: TIFF size 16385 x 3 not supported (1 to 16384 pixels a side"},
        {"huge.tif", with_long(with_long(good, TIFFTAG_IMAGEWIDTH, 200000), TIFFTAG_IMAGELENGTH, 200000),
         "huge.tif: TIFF size 200000 x 200000 not supported"},
        {"claims.tif", with_short(with_short(good, TIFFTAG_IMAGEWIDTH, 8000), TIFFTAG_IMAGELENGTH, 8000),
         "claims.tif: truncated pixel data: the strips hold 48 bytes, the 8000 x 8000 image needs 256000000"},
    };
    for (const Case &c : cases) write_file(tmp.file(c.name), c.bytes);

    StderrCapture capture(tmp.file("stderr.txt"));
    rusage before{};
    ::getrusage(RUSAGE_SELF, &before);
    std::vector<std::string> messages;
    for (const Case &c : cases) messages.push_back(tiff_error(tmp.file(c.name)));
    rusage after{};
    ::getrusage(RUSAGE_SELF, &after);
    const std::string printed = capture.end();

    for (std::size_t k = 0; k < std::size(cases); ++k) {
        INFO("file: ", cases[k].name, "\nexpected: ", cases[k].message, "\nmessage: ", messages[k]);
        CHECK(messages[k].find(cases[k].message) != std::string::npos);
    }
    CHECK(printed == "");
    // claims.tif asks for 8000 x 8000 floats (244 MiB): refused before they were allocated and
    // zeroed, the peak resident size has not grown by that much (ru_maxrss is in KiB).
    CHECK(after.ru_maxrss - before.ru_maxrss < 64 * 1024);
}

// ---------------------------------------------------------------------------------------------
// Previews

TEST_CASE("auto_window: 0.5th and 99.5th percentiles of the pixels above 0") {
    std::vector<float> p;
    for (int i = 1; i <= 1000; ++i) p.push_back(float(i));
    // Air, negatives and non-finite values do not count.
    for (int i = 0; i < 500; ++i) p.push_back(0.0f);
    p.push_back(-7.0f);
    p.push_back(std::numeric_limits<float>::quiet_NaN());
    p.push_back(std::numeric_limits<float>::infinity());
    std::shuffle(p.begin(), p.end(), std::mt19937(7));
    const Window w = auto_window(p.data(), p.size());
    // Ranks 0.005 * 999 = 4.995 and 0.995 * 999 = 994.005 of 1 .. 1000, interpolated.
    CHECK(w.low == doctest::Approx(5.995).epsilon(1e-12));
    CHECK(w.high == doctest::Approx(995.005).epsilon(1e-12));

    const std::vector<float> blank(100, 0.0f);
    const Window b = auto_window(blank.data(), blank.size());
    CHECK(b.low == 0.0);
    CHECK(b.high == 1.0);
    const Window none = auto_window(nullptr, 0);
    CHECK(none.low == 0.0);
    CHECK(none.high == 1.0);
    std::vector<float> flat(100, 0.0f);
    for (int i = 0; i < 50; ++i) flat[std::size_t(i)] = 3.0f;
    const Window fw = auto_window(flat.data(), flat.size());
    CHECK(fw.low == 0.0);
    CHECK(fw.high == 3.0);
}

TEST_CASE("window_to_u8 / window_to_u16: linear between low and high, clipped outside") {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<float> p{-5.0f, 10.0f, 15.0f, 20.0f, 30.0f, nan, 12.5f};
    const Window w{10.0, 20.0};
    CHECK(window_to_u8(p.data(), p.size(), w) == std::vector<std::uint8_t>{0, 0, 128, 255, 255, 0, 64});
    CHECK(window_to_u16(p.data(), p.size(), w) == std::vector<std::uint16_t>{0, 0, 32768, 65535, 65535, 0, 16384});
    // An empty window is a threshold at low.
    CHECK(window_to_u8(p.data(), p.size(), Window{15.0, 15.0}) == std::vector<std::uint8_t>{0, 0, 0, 255, 255, 0, 0});
}

TEST_CASE("PNG and preview files: written, read back, brighter where attenuation is higher") {
    TempDir tmp("preview");
    const int cols = 9, rows = 4;
    std::vector<std::uint8_t> px(cols * rows);
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = std::uint8_t(i * 7);
    write_png_u8(tmp.file("g.png"), px.data(), cols, rows);
    const std::string bytes = read_file(tmp.file("g.png"));
    REQUIRE(bytes.size() > 8);
    CHECK(bytes.substr(0, 8) == "\x89PNG\r\n\x1a\n");

    auto read_png = [](const std::string &path, int &w, int &h) {
        png_image image;
        std::memset(&image, 0, sizeof image);
        image.version = PNG_IMAGE_VERSION;
        REQUIRE(png_image_begin_read_from_file(&image, path.c_str()));
        image.format = PNG_FORMAT_GRAY;
        std::vector<std::uint8_t> out(PNG_IMAGE_SIZE(image));
        REQUIRE(png_image_finish_read(&image, nullptr, out.data(), 0, nullptr));
        w = int(image.width);
        h = int(image.height);
        return out;
    };
    int w = 0, h = 0;
    CHECK(read_png(tmp.file("g.png"), w, h) == px);
    CHECK(w == cols);
    CHECK(h == rows);

    // A "DRR": air (0) around a ramp of line integrals.
    std::vector<float> drr(cols * rows, 0.0f);
    for (int r = 1; r < rows - 1; ++r)
        for (int c = 1; c < cols - 1; ++c) drr[std::size_t(r * cols + c)] = float(c) * 2.0f;
    write_preview(tmp.file("p.png"), drr.data(), cols, rows);
    const std::vector<std::uint8_t> p8 = read_png(tmp.file("p.png"), w, h);
    CHECK(w == cols);
    CHECK(p8[0] == 0);  // air is black
    CHECK(p8[std::size_t(cols + cols - 2)] == 255);  // most attenuation is white
    for (int c = 2; c < cols - 1; ++c) CHECK(p8[std::size_t(cols + c)] > p8[std::size_t(cols + c - 1)]);

    for (const char *name : {"p.tif", "p.TIFF"}) {
        CAPTURE(name);
        write_preview(tmp.file(name), drr.data(), cols, rows);
        const Image img = read_tiff_image(tmp.file(name));
        CHECK(img.cols == cols);
        CHECK(img.pixels[0] == 0.0f);
        CHECK(img.pixels[std::size_t(cols + cols - 2)] == 65535.0f);
        for (int c = 2; c < cols - 1; ++c) CHECK(img.pixels[std::size_t(cols + c)] > img.pixels[std::size_t(cols + c - 1)]);
    }
    CHECK(error_of([&] { write_preview(tmp.file("p.jpg"), drr.data(), cols, rows); }).find("extension") !=
          std::string::npos);
    CHECK(error_of([&] { write_png_u8(tmp.file("no/such/folder/x.png"), px.data(), cols, rows); }).find("x.png") !=
          std::string::npos);
}
