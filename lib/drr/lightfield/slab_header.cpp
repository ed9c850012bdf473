// SPDX-License-Identifier: Apache-2.0
#include "drr/lightfield/slab_header.hpp"

#include <cfloat>
#include <cmath>
#include <cstring>

#include "drr/common/geometry.hpp"
#include "drr/lightfield/checksum.hpp"
#include "drr/lightfield/le_bytes.hpp"

namespace drr {
namespace {

constexpr unsigned char magic[8] = {'D', 'R', 'R', '-', 'S', 'L', 'A', 'B'};
constexpr std::size_t checksum_offset = slab_header_bytes - 8;

// The header's own fields start after magic, version and header size; the value type is a
// 32-bit word of its enum.
class Writer : public le::Writer {
public:
    explicit Writer(unsigned char *out) : le::Writer(out, 16) {}
    void type(const SlabValueType &t) { u32(static_cast<std::uint32_t>(t)); }
};

class Reader : public le::Reader {
public:
    explicit Reader(const unsigned char *in) : le::Reader(in, 16) {}
    void type(SlabValueType &t) { t = static_cast<SlabValueType>(static_cast<std::int32_t>(u32())); }
};

template <typename Io, typename Header>
void fields(Io &io, Header &h) {
    const auto f64s = [&io](auto &array, int n) {
        for (int i = 0; i < n; ++i) io.f64(array[i]);
    };
    const auto axis = [&io](auto &a) {
        io.f64(a.first);
        io.f64(a.step);
        io.i32(a.count);
    };
    io.type(h.type);
    io.f64(h.scale);
    f64s(h.search.lo, 6);
    f64s(h.search.hi, 6);
    io.f64(h.sampling.focal_mm);
    io.f64(h.sampling.image_mm);
    f64s(h.view.source_mm, 3);
    f64s(h.view.detector_center_mm, 3);
    f64s(h.view.detector_u, 3);
    f64s(h.view.detector_v, 3);
    f64s(h.view.pixel_mm, 2);
    io.i32(h.view.cols);
    io.i32(h.view.rows);
    f64s(h.isocenter_ct, 3);
    io.word(h.ct_fingerprint);
    f64s(h.geometry.normal, 3);
    f64s(h.geometry.axis_u, 3);
    f64s(h.geometry.axis_v, 3);
    f64s(h.geometry.focal_origin, 3);
    f64s(h.geometry.image_origin, 3);
    axis(h.geometry.u);
    axis(h.geometry.v);
    axis(h.geometry.s);
    axis(h.geometry.t);
    io.word(h.payload_bytes);
    io.word(h.payload_checksum);
    io.i32(h.shard_index);
    io.i32(h.shard_count);
}

bool finite_all(const double *x, int n) {
    for (int i = 0; i < n; ++i)
        if (!std::isfinite(x[i])) return false;
    return true;
}

bool unit(const Vec3 &x) { return std::isfinite(x.norm()) && std::abs(x.norm() - 1.0) <= axis_tolerance; }

bool axis_ok(const SlabAxis &a) {
    return std::isfinite(a.first) && std::isfinite(a.step) && a.step > 0.0 && a.count >= 2 &&
           a.count <= max_slab_axis_samples;
}

}  // namespace

void slab_shard_slices(const SlabGeometry &g, int shard_index, int shard_count, std::uint64_t *first,
                       std::uint64_t *end) {
    const std::uint64_t slices = std::uint64_t(g.u.count) * std::uint64_t(g.v.count);
    *first = slices * std::uint64_t(shard_index) / std::uint64_t(shard_count);
    *end = slices * std::uint64_t(shard_index + 1) / std::uint64_t(shard_count);
}

std::uint64_t slab_payload_bytes(const SlabHeader &h) {
    const SlabGeometry &g = h.geometry;
    if (!(g.samples() <= max_slab_samples)) return 0;
    std::uint64_t first, end;
    slab_shard_slices(g, h.shard_index, h.shard_count, &first, &end);
    const std::uint64_t per_slice = std::uint64_t(g.s.count) * std::uint64_t(g.t.count);
    // A shard holds float32 whatever the slab's type: a U16 scale needs the whole slab.
    const std::uint64_t value_bytes = h.shard_count > 1 ? 4 : slab_value_bytes(h.type);
    return (end - first) * per_slice * value_bytes;
}

Status check_slab_header(const SlabHeader &h) {
    if (h.version != slab_format_version) return Status::version;
    if (h.type != SlabValueType::f32 && h.type != SlabValueType::f16 && h.type != SlabValueType::u16)
        return Status::format;
    // The kernels multiply by the scale as a float: it must be a normal float, and the largest
    // sample it gives a line integral (found by fuzzing: a scale of 3e38 rendered infinities).
    if (!std::isfinite(h.scale) || !(h.scale >= double(FLT_MIN)) || !(h.scale * 65535.0 <= max_line_integral))
        return Status::format;
    if (h.type != SlabValueType::u16 && h.scale != 1.0) return Status::format;
    if (!finite_all(h.search.lo, 6) || !finite_all(h.search.hi, 6)) return Status::format;
    for (int a = 0; a < 6; ++a)
        if (!(h.search.lo[a] <= h.search.hi[a])) return Status::format;
    if (!std::isfinite(h.sampling.focal_mm) || !(h.sampling.focal_mm > 0.0) || !std::isfinite(h.sampling.image_mm) ||
        !(h.sampling.image_mm > 0.0))
        return Status::format;
    Config any_size;
    any_size.max_cols = any_size.max_rows = max_detector_pixels;
    if (check_view(h.view, any_size) != Status::ok) return Status::format;
    if (!finite_all(h.isocenter_ct, 3)) return Status::format;
    const SlabGeometry &g = h.geometry;
    if (!unit(g.normal) || !unit(g.axis_u) || !unit(g.axis_v)) return Status::format;
    if (!std::isfinite(g.focal_origin.norm()) || !std::isfinite(g.image_origin.norm())) return Status::format;
    if (!axis_ok(g.u) || !axis_ok(g.v) || !axis_ok(g.s) || !axis_ok(g.t)) return Status::format;
    // A slice is rendered as one image: its pixel count must fit the renderer's int tiles.
    if (double(g.s.count) * double(g.t.count) > double(max_slab_slice_samples)) return Status::format;
    if (!(g.samples() <= max_slab_samples)) return Status::format;
    if (h.shard_count < 1 || h.shard_count > max_slab_shards || h.shard_index < 0 || h.shard_index >= h.shard_count)
        return Status::format;
    if (h.shard_count > 1 && h.scale != 1.0) return Status::format;
    const std::uint64_t bytes = slab_payload_bytes(h);
    if (bytes == 0 && h.shard_count == 1) return Status::format;
    if (h.payload_bytes != bytes) return Status::format;
    return Status::ok;
}

void seal_slab_header(unsigned char *header) {
    le::put_u64(header + checksum_offset, checksum64(header, checksum_offset));
}

Status write_slab_header(const SlabHeader &h, unsigned char *out) {
    const Status status = check_slab_header(h);
    if (status != Status::ok) return Status::format;
    unsigned char bytes[slab_header_bytes] = {};
    std::memcpy(bytes, magic, sizeof magic);
    Writer w(bytes);
    fields(w, h);
    // Version and header size sit right after the magic, where any version can find them.
    le::put_u32(bytes + 8, h.version);
    le::put_u32(bytes + 12, std::uint32_t(slab_header_bytes));
    seal_slab_header(bytes);
    std::memcpy(out, bytes, slab_header_bytes);
    return Status::ok;
}

Status read_slab_header(const unsigned char *in, std::size_t bytes, SlabHeader *out) {
    if (bytes < slab_header_bytes) return Status::truncated;
    if (std::memcmp(in, magic, sizeof magic) != 0) return Status::format;
    const std::uint32_t version = le::get_u32(in + 8), header_size = le::get_u32(in + 12);
    if (version != slab_format_version) return Status::version;
    if (checksum64(in, checksum_offset) != le::get_u64(in + checksum_offset)) return Status::checksum;
    if (header_size != slab_header_bytes) return Status::format;
    SlabHeader h;
    h.version = version;
    Reader r(in);
    fields(r, h);
    const Status status = check_slab_header(h);
    if (status != Status::ok) return status;
    *out = h;
    return Status::ok;
}

}  // namespace drr
