// SPDX-License-Identifier: Apache-2.0
#include "common/slab_file.hpp"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <stdexcept>
#include <vector>

#include "common/scene.hpp"
#include "common/session.hpp"

namespace drr::tools {
namespace {

[[noreturn]] void fail(const std::string &path, const std::string &what) {
    throw std::runtime_error(path + ": " + what);
}

std::uint64_t file_size(const std::string &path) {
    std::error_code error;
    const std::uintmax_t bytes = std::filesystem::file_size(path, error);
    if (error) fail(path, "cannot read the slab file: " + error.message());
    return bytes;
}

void read_exactly(std::ifstream &in, unsigned char *to, std::uint64_t bytes, const std::string &path) {
    in.read(reinterpret_cast<char *>(to), std::streamsize(bytes));
    if (!in || std::uint64_t(in.gcount()) != bytes) fail(path, "read failed");
}

drr_slab_info check_header(const unsigned char *header, std::size_t bytes, const std::string &path) {
    drr_slab_info info;
    const drr_status status = drr_slab_read_header(header, bytes, &info);
    if (status != DRR_OK) fail(path, std::string("not a usable slab: ") + drr_status_string(status));
    return info;
}

std::vector<unsigned char> read_header_bytes(const std::string &path) {
    const std::uint64_t bytes = file_size(path);
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, "cannot open");
    std::vector<unsigned char> header(std::size_t(std::min<std::uint64_t>(bytes, DRR_SLAB_HEADER_BYTES)));
    read_exactly(in, header.data(), header.size(), path);
    return header;
}

}  // namespace

void SlabBlob::FreeAligned::operator()(unsigned char *p) const { std::free(p); }

SlabBlob::SlabBlob(std::size_t bytes) : size_(bytes) {
    const std::size_t rounded = (bytes + DRR_SLAB_ALIGNMENT - 1) / DRR_SLAB_ALIGNMENT * DRR_SLAB_ALIGNMENT;
    bytes_.reset(static_cast<unsigned char *>(std::aligned_alloc(DRR_SLAB_ALIGNMENT, rounded == 0 ? 64 : rounded)));
    if (!bytes_) throw std::bad_alloc();
}

drr_slab_info read_slab_header_file(const std::string &path) {
    const std::vector<unsigned char> header = read_header_bytes(path);
    return check_header(header.data(), header.size(), path);
}

SlabBlob read_slab_file(const std::string &path, drr_slab_info *info) {
    const std::uint64_t bytes = file_size(path);
    if (bytes > SIZE_MAX) fail(path, "larger than this machine's address space");
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, "cannot open");
    SlabBlob blob{std::size_t(bytes)};
    read_exactly(in, blob.data(), bytes, path);
    *info = check_header(blob.data(), blob.size(), path);
    return blob;
}

void write_slab_file(const std::string &path, drr_slab_info info, const void *payload,
                     const drr_slab_accuracy *accuracy) {
    check(drr_slab_checksum(payload, std::size_t(info.payload_bytes), &info.payload_checksum), "drr_slab_checksum");
    std::vector<unsigned char> header(DRR_SLAB_HEADER_BYTES);
    check(drr_slab_write_header(&info, header.data(), header.size()), "drr_slab_write_header");
    if (accuracy != nullptr)
        check(drr_slab_write_accuracy(accuracy, header.data(), header.size()), "drr_slab_write_accuracy");
    const std::string temporary = path + ".part";
    {
        std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
        if (!out) fail(temporary, "cannot create");
        out.write(reinterpret_cast<const char *>(header.data()), std::streamsize(header.size()));
        out.write(static_cast<const char *>(payload), std::streamsize(info.payload_bytes));
        out.close();
        if (!out) fail(temporary, "write failed (disk full?)");
    }
    std::error_code error;
    std::filesystem::rename(temporary, path, error);
    if (error) fail(path, "cannot rename the finished slab into place: " + error.message());
}

SlabBlob make_slab_blob(drr_slab_info info, const void *payload) {
    check(drr_slab_checksum(payload, std::size_t(info.payload_bytes), &info.payload_checksum), "drr_slab_checksum");
    SlabBlob blob(DRR_SLAB_HEADER_BYTES + std::size_t(info.payload_bytes));
    check(drr_slab_write_header(&info, blob.data(), DRR_SLAB_HEADER_BYTES), "drr_slab_write_header");
    std::memcpy(blob.data() + DRR_SLAB_HEADER_BYTES, payload, std::size_t(info.payload_bytes));
    return blob;
}

drr_slab_accuracy read_slab_accuracy_file(const std::string &path) {
    const std::vector<unsigned char> header = read_header_bytes(path);
    drr_slab_accuracy accuracy{};
    accuracy.struct_size = sizeof accuracy;
    const drr_status status = drr_slab_read_accuracy(header.data(), header.size(), &accuracy);
    if (status != DRR_OK) fail(path, std::string("accuracy record refused: ") + drr_status_string(status));
    return accuracy;
}

void write_slab_accuracy_file(const std::string &path, const drr_slab_accuracy &accuracy) {
    std::vector<unsigned char> header = read_header_bytes(path);
    check(drr_slab_write_accuracy(&accuracy, header.data(), header.size()), "drr_slab_write_accuracy (" + path + ")");
    std::fstream out(path, std::ios::binary | std::ios::in | std::ios::out);
    if (!out) fail(path, "cannot open for writing");
    out.write(reinterpret_cast<const char *>(header.data()), std::streamsize(header.size()));
    out.close();
    if (!out) fail(path, "write failed");
}

SlabBlob attach_slab_file(const Session &session, bool loaded, int view, const std::string &path) {
    drr_slab_info info;
    SlabBlob blob = read_slab_file(path, &info);
    if (loaded) {
        check(drr_slab_load_begin(session.context(), view, blob.size()), "drr_slab_load_begin");
        constexpr std::size_t chunk = std::size_t(1) << 20;
        for (std::size_t at = 0; at < blob.size(); at += chunk)
            check(drr_slab_load_chunk(session.context(), view, blob.data() + at, std::min(chunk, blob.size() - at)),
                  "drr_slab_load_chunk");
        check(drr_slab_load_end(session.context(), view), "drr_slab_load_end (" + path + ")");
    } else {
        check(drr_attach_slab(session.context(), view, blob.data(), blob.size()), "drr_attach_slab (" + path + ")");
    }
    return blob;
}

std::string describe_slab(const drr_slab_info &s) {
    char text[4096];
    const auto axis = [](const drr_slab_axis &a) {
        char line[128];
        std::snprintf(line, sizeof line, "%d samples from %.4f mm, step %.4f mm", a.count, a.first_mm, a.step_mm);
        return std::string(line);
    };
    const double samples = double(s.payload_bytes) / (s.value_type == DRR_SLAB_F32 || s.shard_count > 1 ? 4.0 : 2.0);
    std::snprintf(text, sizeof text,
                  "format version   %u\n"
                  "value type       %s (scale %.9g per unit)%s\n"
                  "shard            %d of %d\n"
                  "payload          %" PRIu64 " bytes (%.1f MiB), %.0f samples, checksum %016" PRIx64
                  "\n"
                  "file             %" PRIu64
                  " bytes\n"
                  "CT fingerprint   %016" PRIx64
                  "\n"
                  "isocentre (CT)   %.3f, %.3f, %.3f mm\n"
                  "view: source     %.3f, %.3f, %.3f mm (room)\n"
                  "      detector   %.3f, %.3f, %.3f mm, %dx%d pixels of %.4f x %.4f mm\n"
                  "search space     rx %+.2f..%+.2f, ry %+.2f..%+.2f, rz %+.2f..%+.2f deg; "
                  "tx %+.2f..%+.2f, ty %+.2f..%+.2f, tz %+.2f..%+.2f mm\n"
                  "sampling         focal plane %.4f mm, image plane %.4f mm\n"
                  "normal (CT)      %.6f, %.6f, %.6f\n"
                  "u axis           %s\n"
                  "v axis           %s\n"
                  "s axis           %s\n"
                  "t axis           %s\n",
                  s.version, slab_value_type_name(s.value_type), s.scale,
        s.shard_count > 1 ? "; the whole slab's, this shard holds float32" : "", s.shard_index, s.shard_count, s.payload_bytes,
                  double(s.payload_bytes) / 1048576.0, samples, s.payload_checksum,
                  std::uint64_t(s.payload_bytes + DRR_SLAB_HEADER_BYTES), s.ct_fingerprint, s.isocenter_ct_mm[0],
                  s.isocenter_ct_mm[1], s.isocenter_ct_mm[2], s.view.source_mm[0], s.view.source_mm[1],
                  s.view.source_mm[2], s.view.detector_center_mm[0], s.view.detector_center_mm[1],
                  s.view.detector_center_mm[2], s.view.cols, s.view.rows, s.view.pixel_mm[0], s.view.pixel_mm[1],
                  s.search.lo[0], s.search.hi[0], s.search.lo[1], s.search.hi[1], s.search.lo[2], s.search.hi[2],
                  s.search.lo[3], s.search.hi[3], s.search.lo[4], s.search.hi[4], s.search.lo[5], s.search.hi[5],
                  s.focal_mm, s.image_mm, s.normal[0], s.normal[1], s.normal[2], axis(s.u).c_str(), axis(s.v).c_str(),
                  axis(s.s).c_str(), axis(s.t).c_str());
    return text;
}

}  // namespace drr::tools
