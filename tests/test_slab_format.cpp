// SPDX-License-Identifier: Apache-2.0
// Slab headers and refusals through drr.h alone: the header round trip (every field back as
// written, same bytes again), each bad header, blob or attach with its own status (leaving the
// context and the slab attached before alone), the header-size byte, and the refusals of slice
// building and planning, each leaving its output alone.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "slab_support.hpp"

using namespace drr::test;
using namespace drr::test::lightfield;

namespace {

// An attach that must be refused with `expected`: the context stays byte for byte as it was, so
// the slab attached before still renders `image` at `pose`.
void expect_attach_refused(Scene &scene, const void *blob, std::size_t bytes, drr_status expected,
                           const drr_pose &pose, const std::vector<float> &image, const char *what) {
    expect_refused(scene.mem, expected, what, [&] { return drr_attach_slab(scene.ctx(), 0, blob, bytes); });
    CHECK_MESSAGE(same_floats(scene.render(DRR_METHOD_LIGHTFIELD, pose), image), what, ": earlier slab lost");
}

void expect_attach_refused(Scene &scene, const Blob &blob, drr_status expected, const drr_pose &pose,
                           const std::vector<float> &image, const char *what) {
    expect_attach_refused(scene, blob.data(), blob.size(), expected, pose, image, what);
}

// The blob followed by `extra` zero bytes that are not part of it.
Blob with_zeros_after(const Blob &blob, std::size_t extra) {
    Blob out(blob.size() + extra);
    std::memcpy(out.data(), blob.data(), blob.size());
    std::memset(out.data() + blob.size(), 0, extra);
    return out;
}

// The slab of a scene that differs from the default one in `change`.
template <typename Change>
Slab slab_of_other_scene(Change change) {
    Setup setup;
    change(setup);
    Scene other(setup);
    return build_slab(other);
}

// The header's fields after its first 16 bytes (magic, version, header size), in the order and
// the little-endian packed form that drr_slab_write_header() gives them ("Slab header: a NaN or an
// infinity..." checks that this is so), so that a test can write a header it would refuse.
enum class FieldKind { i32, u64, f64 };
struct HeaderField {
    const char *name;
    std::size_t offset;  // in drr_slab_info
    FieldKind kind;
    int count;
};
#define DRR_HEADER_FIELD(member, kind, count) \
    HeaderField { #member, offsetof(drr_slab_info, member), FieldKind::kind, count }
#define DRR_HEADER_AXIS(axis)                                                        \
    DRR_HEADER_FIELD(axis.first_mm, f64, 1), DRR_HEADER_FIELD(axis.step_mm, f64, 1), \
        DRR_HEADER_FIELD(axis.count, i32, 1)
constexpr HeaderField header_fields[] = {DRR_HEADER_FIELD(value_type, i32, 1),
                                         DRR_HEADER_FIELD(scale, f64, 1),
                                         DRR_HEADER_FIELD(search.lo, f64, 6),
                                         DRR_HEADER_FIELD(search.hi, f64, 6),
                                         DRR_HEADER_FIELD(focal_mm, f64, 1),
                                         DRR_HEADER_FIELD(image_mm, f64, 1),
                                         DRR_HEADER_FIELD(view.source_mm, f64, 3),
                                         DRR_HEADER_FIELD(view.detector_center_mm, f64, 3),
                                         DRR_HEADER_FIELD(view.detector_u, f64, 3),
                                         DRR_HEADER_FIELD(view.detector_v, f64, 3),
                                         DRR_HEADER_FIELD(view.pixel_mm, f64, 2),
                                         DRR_HEADER_FIELD(view.cols, i32, 1),
                                         DRR_HEADER_FIELD(view.rows, i32, 1),
                                         DRR_HEADER_FIELD(isocenter_ct_mm, f64, 3),
                                         DRR_HEADER_FIELD(ct_fingerprint, u64, 1),
                                         DRR_HEADER_FIELD(normal, f64, 3),
                                         DRR_HEADER_FIELD(axis_u, f64, 3),
                                         DRR_HEADER_FIELD(axis_v, f64, 3),
                                         DRR_HEADER_FIELD(focal_origin_mm, f64, 3),
                                         DRR_HEADER_FIELD(image_origin_mm, f64, 3),
                                         DRR_HEADER_AXIS(u),
                                         DRR_HEADER_AXIS(v),
                                         DRR_HEADER_AXIS(s),
                                         DRR_HEADER_AXIS(t),
                                         DRR_HEADER_FIELD(payload_bytes, u64, 1),
                                         DRR_HEADER_FIELD(payload_checksum, u64, 1),
                                         DRR_HEADER_FIELD(shard_index, i32, 1),
                                         DRR_HEADER_FIELD(shard_count, i32, 1)};
#undef DRR_HEADER_AXIS
#undef DRR_HEADER_FIELD

std::size_t field_bytes(FieldKind kind) { return kind == FieldKind::i32 ? 4 : 8; }

// The header of `info` written without any check over the first 16 bytes of `header`, its
// checksum made right: what a sick tool would write.
std::vector<unsigned char> unchecked_header(const drr_slab_info &info, std::vector<unsigned char> header) {
    const auto *from = reinterpret_cast<const unsigned char *>(&info);
    std::size_t at = 16;
    for (const HeaderField &field : header_fields)
        for (int i = 0; i < field.count; ++i) {
            const std::size_t size = field_bytes(field.kind);
            uint64_t bits = 0;
            if (field.kind == FieldKind::i32) {
                uint32_t word;
                std::memcpy(&word, from + field.offset + std::size_t(i) * size, size);
                bits = word;
            } else {
                std::memcpy(&bits, from + field.offset + std::size_t(i) * size, size);
            }
            for (std::size_t b = 0; b < size; ++b) header[at++] = uint8_t(bits >> (8 * b));
        }
    uint64_t sum = 0;
    REQUIRE(drr_slab_checksum(header.data(), DRR_SLAB_HEADER_BYTES - 8, &sum) == DRR_OK);
    for (std::size_t b = 0; b < 8; ++b) header[DRR_SLAB_HEADER_BYTES - 8 + b] = uint8_t(sum >> (8 * b));
    return header;
}

}  // namespace

TEST_CASE("Slab header: drr_slab_read_header gives back what drr_slab_write_header was given" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    Scene scene;
    const Slab slab = build_slab(scene);
    const drr_slab_info &info = slab.info;

    // The plan: what it was built for, planes as drr.h describes them, a payload of float32.
    uint64_t fingerprint = 0;
    REQUIRE(drr_ct_fingerprint(scene.ctx(), &fingerprint) == DRR_OK);
    CHECK(info.version == DRR_SLAB_FORMAT_VERSION);
    CHECK(info.value_type == DRR_SLAB_F32);
    CHECK(info.scale == 1.0);
    CHECK(same_bits(info.search, search_space));
    CHECK(info.focal_mm == focal_mm);
    CHECK(info.image_mm == image_mm);
    CHECK(same_view(info.view, scene.view));
    CHECK(same_bits(info.isocenter_ct_mm, scene.setup.isocenter));
    CHECK(info.ct_fingerprint == fingerprint);
    CHECK(same_bits(info.axis_u, scene.view.detector_u));
    CHECK(same_bits(info.axis_v, scene.view.detector_v));
    CHECK(dot(vec(info.normal), vec(scene.view.detector_center_mm) - vec(scene.view.source_mm)) > 0.0);
    CHECK(std::abs(dot(vec(info.normal), vec(info.axis_u))) < 1e-12);
    CHECK(std::abs(dot(vec(info.normal), vec(info.axis_v))) < 1e-12);
    // At the identity pose x_ct = x_room + isocentre: the source and the isocentre in the CT frame.
    for (int a = 0; a < 3; ++a) {
        CHECK(info.focal_origin_mm[a] == scene.view.source_mm[a] + scene.setup.isocenter[a]);
        CHECK(info.image_origin_mm[a] == scene.setup.isocenter[a]);
    }
    CHECK(info.payload_bytes == slab_samples(info) * sizeof(float));
    CHECK(info.shard_index == 0);
    CHECK(info.shard_count == 1);
    uint64_t sum = 0;
    REQUIRE(drr_slab_checksum(slab.samples(), info.payload_bytes, &sum) == DRR_OK);
    CHECK(info.payload_checksum == sum);
    CHECK(sum != 0);

    drr_slab_info read;
    REQUIRE(drr_slab_read_header(slab.blob.data(), DRR_SLAB_HEADER_BYTES, &read) == DRR_OK);
    check_same_info(read, info);
    // Writing what was read gives the same bytes: nothing is lost or normalised on the way.
    std::vector<unsigned char> again(DRR_SLAB_HEADER_BYTES);
    REQUIRE(drr_slab_write_header(&read, again.data(), again.size()) == DRR_OK);
    CHECK(std::memcmp(again.data(), slab.blob.data(), DRR_SLAB_HEADER_BYTES) == 0);

    SUBCASE("reading refuses a short, foreign, newer or corrupt header, and leaves *out alone") {
        const auto refused = [&](const unsigned char *bytes, std::size_t size, drr_status expected, const char *what) {
            drr_slab_info out;
            std::memset(&out, 0xa5, sizeof out);
            drr_slab_info before;
            std::memcpy(&before, &out, sizeof out);
            const drr_status got = drr_slab_read_header(bytes, size, &out);
            CHECK_MESSAGE(got == expected, what, ": got ", drr_status_string(got));
            CHECK_MESSAGE(std::memcmp(&out, &before, sizeof out) == 0, what, ": *out written");
        };
        std::vector<unsigned char> header(slab.blob.data(), slab.blob.data() + DRR_SLAB_HEADER_BYTES);
        refused(header.data(), DRR_SLAB_HEADER_BYTES - 1, DRR_ERR_TRUNCATED, "short");
        refused(nullptr, DRR_SLAB_HEADER_BYTES, DRR_ERR_ARGUMENT, "NULL slab");
        CHECK(drr_slab_read_header(header.data(), header.size(), nullptr) == DRR_ERR_ARGUMENT);
        std::vector<unsigned char> bad = header;
        bad[0] ^= 0x01;
        refused(bad.data(), bad.size(), DRR_ERR_FORMAT, "magic");
        bad = header;
        bad[8] = uint8_t(DRR_SLAB_FORMAT_VERSION + 1);
        refused(bad.data(), bad.size(), DRR_ERR_VERSION, "version");
        bad = header;
        bad[300] ^= 0x10;
        refused(bad.data(), bad.size(), DRR_ERR_CHECKSUM, "header byte");
        // No alignment is needed to read a header.
        std::vector<unsigned char> shifted(DRR_SLAB_HEADER_BYTES + 1);
        std::memcpy(shifted.data() + 1, header.data(), DRR_SLAB_HEADER_BYTES);
        drr_slab_info out;
        CHECK(drr_slab_read_header(shifted.data() + 1, DRR_SLAB_HEADER_BYTES, &out) == DRR_OK);
    }
    SUBCASE("writing refuses an inconsistent header or a short buffer, and leaves the buffer alone") {
        std::vector<unsigned char> out(DRR_SLAB_HEADER_BYTES, 0x5a);
        const std::vector<unsigned char> before = out;
        drr_slab_info bad = info;
        bad.payload_bytes += 4;
        CHECK(drr_slab_write_header(&bad, out.data(), out.size()) == DRR_ERR_FORMAT);
        bad = info;
        bad.normal[0] += 0.5;  // not unit
        CHECK(drr_slab_write_header(&bad, out.data(), out.size()) == DRR_ERR_FORMAT);
        CHECK(drr_slab_write_header(&info, out.data(), out.size() - 1) == DRR_ERR_MEMORY);
        CHECK(drr_slab_write_header(nullptr, out.data(), out.size()) == DRR_ERR_ARGUMENT);
        CHECK(drr_slab_write_header(&info, nullptr, out.size()) == DRR_ERR_ARGUMENT);
        CHECK(out == before);
    }
}

TEST_CASE("Slab header: a NaN or an infinity in any number, or a bad count, is refused by writing and by reading" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    Scene scene;
    const Slab slab = build_slab(scene);
    const std::vector<unsigned char> written(slab.blob.data(), slab.blob.data() + DRR_SLAB_HEADER_BYTES);
    // Only magic, version and header size: every other byte comes from the fields.
    std::vector<unsigned char> blank(DRR_SLAB_HEADER_BYTES, 0);
    std::memcpy(blank.data(), written.data(), 16);
    // The table above is drr_slab_write_header()'s layout: it gives back the very bytes.
    REQUIRE(unchecked_header(slab.info, blank) == written);

    // Writing refuses `bad` and leaves the buffer alone; reading the same fields with a right
    // checksum refuses them and leaves *out alone; so does attaching them with the payload.
    const auto refused = [&](const drr_slab_info &bad, const std::string &what) {
        CAPTURE(what);
        std::vector<unsigned char> out(DRR_SLAB_HEADER_BYTES, 0x5a);
        CHECK(drr_slab_write_header(&bad, out.data(), out.size()) == DRR_ERR_FORMAT);
        CHECK(std::all_of(out.begin(), out.end(), [](unsigned char b) { return b == 0x5a; }));
        const std::vector<unsigned char> header = unchecked_header(bad, blank);
        Unwritten<drr_slab_info> read;
        CHECK(drr_slab_read_header(header.data(), header.size(), &read.value) == DRR_ERR_FORMAT);
        CHECK_FALSE(read.written());
        Blob blob = slab.blob;
        std::memcpy(blob.data(), header.data(), header.size());
        expect_refused(scene.mem, DRR_ERR_FORMAT, what.c_str(),
                       [&] { return drr_attach_slab(scene.ctx(), 0, blob.data(), blob.size()); });
    };
    int numbers = 0;
    for (const HeaderField &field : header_fields) {
        if (field.kind != FieldKind::f64) continue;
        for (int i = 0; i < field.count; ++i, ++numbers)
            for (double bad : {nan_value, inf_value, -inf_value}) {
                drr_slab_info info = slab.info;
                std::memcpy(reinterpret_cast<unsigned char *>(&info) + field.offset + std::size_t(i) * sizeof(double),
                            &bad, sizeof bad);
                refused(info, std::string(field.name) + "[" + std::to_string(i) + "] = " + std::to_string(bad));
            }
    }
    CHECK(numbers == 55);  // every double of drr_slab_info

    // Counts: the value type, the detector, the sample grid (at least 2 a side; the payload size
    // made to agree where the counts give one), the shard.
    const auto with_count = [&](int32_t drr_slab_info::*member, int32_t value) {
        drr_slab_info info = slab.info;
        info.*member = value;
        return info;
    };
    const auto with_axis_count = [&](drr_slab_axis drr_slab_info::*axis, int32_t value) {
        drr_slab_info info = slab.info;
        (info.*axis).count = value;
        if (value >= 1) info.payload_bytes = slab_samples(info) * sizeof(float);
        return info;
    };
    for (int32_t type : {0, -1, DRR_SLAB_U16 + 1})
        refused(with_count(&drr_slab_info::value_type, type), "value_type = " + std::to_string(type));
    for (int32_t side : {0, -1})
        for (int32_t drr_view::*member : {&drr_view::cols, &drr_view::rows}) {
            drr_slab_info info = slab.info;
            info.view.*member = side;
            refused(info,
                    std::string(member == &drr_view::cols ? "view.cols" : "view.rows") + " = " + std::to_string(side));
        }
    const std::pair<const char *, drr_slab_axis drr_slab_info::*> axes[] = {
        {"u", &drr_slab_info::u}, {"v", &drr_slab_info::v}, {"s", &drr_slab_info::s}, {"t", &drr_slab_info::t}};
    for (const auto &[name, axis] : axes)
        for (int32_t count : {-1, 0, 1})
            refused(with_axis_count(axis, count), std::string(name) + ".count = " + std::to_string(count));
    for (int32_t count : {-1, 0})
        refused(with_count(&drr_slab_info::shard_count, count), "shard_count = " + std::to_string(count));
    for (int32_t index : {-1, 1})  // of shard_count 1
        refused(with_count(&drr_slab_info::shard_index, index), "shard_index = " + std::to_string(index));
}

TEST_CASE("Attach: each bad slab has its own status, and the slab attached before stays" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    Scene scene;
    const Slab good = build_slab(scene);
    REQUIRE(drr_attach_slab(scene.ctx(), 0, good.blob.data(), good.blob.size()) == DRR_OK);
    const drr_pose &pose = inside_poses[0];
    const std::vector<float> image = scene.render(DRR_METHOD_LIGHTFIELD, pose);
    const Blob &blob = good.blob;

    // Arguments.
    expect_attach_refused(scene, nullptr, blob.size(), DRR_ERR_ARGUMENT, pose, image, "NULL slab");
    CHECK(drr_attach_slab(scene.ctx(), 1, blob.data(), blob.size()) == DRR_ERR_CAPACITY);
    CHECK(drr_attach_slab(scene.ctx(), -1, blob.data(), blob.size()) == DRR_ERR_ARGUMENT);

    // Short or corrupt blobs.
    expect_attach_refused(scene, blob.data(), DRR_SLAB_HEADER_BYTES - 1, DRR_ERR_TRUNCATED, pose, image,
                          "shorter than a header");
    expect_attach_refused(scene, blob.data(), 0, DRR_ERR_TRUNCATED, pose, image, "no bytes");
    expect_attach_refused(scene, blob.data(), blob.size() - 1, DRR_ERR_TRUNCATED, pose, image, "payload cut short");
    expect_attach_refused(scene, blob.data(), DRR_SLAB_HEADER_BYTES, DRR_ERR_TRUNCATED, pose, image,
                          "header alone");
    // A blob is exactly header + payload: bytes past the payload are not a slab (a caller passing
    // its allocation's rounded size, or two slabs back to back).
    const Blob longer = with_zeros_after(blob, DRR_SLAB_ALIGNMENT);
    for (std::size_t extra : {std::size_t(1), std::size_t(DRR_SLAB_ALIGNMENT)}) {
        CAPTURE(extra);
        expect_attach_refused(scene, longer.data(), blob.size() + extra, DRR_ERR_FORMAT, pose, image,
                              "bytes past the payload");
    }
    expect_attach_refused(scene, with_byte_flipped(blob, 0), DRR_ERR_FORMAT, pose, image, "magic");
    expect_attach_refused(scene, with_byte_flipped(blob, 7), DRR_ERR_FORMAT, pose, image, "magic, last byte");
    Blob newer = blob;
    const uint32_t version = DRR_SLAB_FORMAT_VERSION + 1;
    for (int i = 0; i < 4; ++i) newer.data()[8 + i] = uint8_t(version >> (8 * i));  // little-endian
    expect_attach_refused(scene, newer, DRR_ERR_VERSION, pose, image, "format version");
    Blob oldest = blob;
    std::memset(oldest.data() + 8, 0, 4);
    expect_attach_refused(scene, oldest, DRR_ERR_VERSION, pose, image, "format version 0");
    // Any other header byte, up to and into the checksum itself; bytes past the fields too.
    for (std::size_t at : {std::size_t(16), std::size_t(333), std::size_t(900),
                           std::size_t(DRR_SLAB_HEADER_BYTES - 9), std::size_t(DRR_SLAB_HEADER_BYTES - 8),
                           std::size_t(DRR_SLAB_HEADER_BYTES - 1)}) {
        CAPTURE(at);
        expect_attach_refused(scene, with_byte_flipped(blob, at), DRR_ERR_CHECKSUM, pose, image, "header byte");
    }
    for (std::size_t at : {std::size_t(DRR_SLAB_HEADER_BYTES),
                           std::size_t(DRR_SLAB_HEADER_BYTES + good.info.payload_bytes / 2), blob.size() - 1}) {
        CAPTURE(at);
        expect_attach_refused(scene, with_byte_flipped(blob, at), DRR_ERR_CHECKSUM, pose, image, "payload byte");
    }
    // A whole slab at an address off DRR_SLAB_ALIGNMENT.
    Blob room(blob.size() + DRR_SLAB_ALIGNMENT);
    for (std::size_t offset : {std::size_t(1), std::size_t(4), std::size_t(DRR_SLAB_ALIGNMENT / 2)}) {
        CAPTURE(offset);
        std::memcpy(room.data() + offset, blob.data(), blob.size());
        expect_attach_refused(scene, room.data() + offset, blob.size(), DRR_ERR_ALIGNMENT, pose, image,
                              "misaligned");
    }

    // Valid slabs made for another scene.
    expect_attach_refused(scene, slab_of_other_scene([](Setup &s) { s.other_ct = true; }).blob, DRR_ERR_MISMATCH,
                          pose, image, "another CT");
    expect_attach_refused(scene, slab_of_other_scene([](Setup &s) { s.gantry_deg = 10.0; }).blob, DRR_ERR_MISMATCH,
                          pose, image, "another gantry angle");
    expect_attach_refused(scene, slab_of_other_scene([](Setup &s) { s.cols = detector_cols + 2; }).blob,
                          DRR_ERR_MISMATCH, pose, image, "another detector");
    expect_attach_refused(scene, slab_of_other_scene([](Setup &s) { s.isocenter[0] = 1.0; }).blob,
                          DRR_ERR_MISMATCH, pose, image, "another isocentre");

    // Headers rewritten with a valid checksum: consistent by themselves, not this view's planes.
    const auto refused_rewrite = [&](auto change, const char *what) {
        const Slab bad = rewritten(good, change);
        drr_slab_info read;
        REQUIRE(drr_slab_read_header(bad.blob.data(), bad.blob.size(), &read) == DRR_OK);
        expect_attach_refused(scene, bad.blob, DRR_ERR_MISMATCH, pose, image, what);
    };
    refused_rewrite(
        [](drr_slab_info &i) {
            for (double &x : i.normal) x = -x;
        },
        "reversed normal");
    refused_rewrite([](drr_slab_info &i) { std::swap(i.axis_u, i.axis_v); }, "swapped plane axes");
    refused_rewrite([](drr_slab_info &i) { i.focal_origin_mm[0] += 0.5; }, "focal plane moved");
    refused_rewrite([](drr_slab_info &i) { i.image_origin_mm[2] += 0.5; }, "image plane moved");
    refused_rewrite([](drr_slab_info &i) { i.view.pixel_mm[1] *= 1.01; }, "view of other pixels");
    refused_rewrite([](drr_slab_info &i) { i.isocenter_ct_mm[1] += 0.01; }, "other isocentre");
    refused_rewrite([](drr_slab_info &i) { i.ct_fingerprint ^= 1; }, "other fingerprint");

    // A shard is a valid slab file, but only whole slabs attach.
    for (int shard = 0; shard < 2; ++shard) {
        CAPTURE(shard);
        const uint64_t slices = uint64_t(good.info.u.count) * uint64_t(good.info.v.count);
        const uint64_t first = slices * uint64_t(shard) / 2, end = slices * uint64_t(shard + 1) / 2;
        drr_slab_info info = good.info;
        info.shard_index = shard;
        info.shard_count = 2;
        info.payload_bytes = (end - first) * slice_samples(info) * sizeof(float);
        const Slab part = make_slab(info, good.samples() + first * slice_samples(info), info.payload_bytes);
        drr_slab_info read;
        REQUIRE(drr_slab_read_header(part.blob.data(), part.blob.size(), &read) == DRR_OK);
        CHECK(read.shard_count == 2);
        expect_attach_refused(scene, part.blob, DRR_ERR_FORMAT, pose, image, "shard");
    }

    // And after all that the good slab attaches again.
    CHECK(drr_attach_slab(scene.ctx(), 0, blob.data(), blob.size()) == DRR_OK);
    CHECK(same_floats(scene.render(DRR_METHOD_LIGHTFIELD, pose), image));
}

TEST_CASE("Chunked load: the bytes announced are the slab's length, neither fewer nor more" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    Scene scene;
    const Slab good = build_slab(scene);
    const Blob &blob = good.blob;
    Setup setup;
    setup.slab_buffer_bytes = blob.size() + DRR_SLAB_ALIGNMENT;
    Scene loader(setup);
    const Blob longer = with_zeros_after(blob, DRR_SLAB_ALIGNMENT);
    // Every announced byte arrives; the end refuses, changes nothing, and the view has no slab.
    const auto refused_load = [&](std::size_t bytes, drr_status expected, const char *what) {
        REQUIRE(drr_slab_load_begin(loader.ctx(), 0, bytes) == DRR_OK);
        REQUIRE(drr_slab_load_chunk(loader.ctx(), 0, longer.data(), bytes) == DRR_OK);
        expect_refused(loader.mem, expected, what, [&] { return drr_slab_load_end(loader.ctx(), 0); });
        expect_render_refused(loader.ctx(), 0, DRR_METHOD_LIGHTFIELD, identity, loader.pixels(), DRR_ERR_STATE, what);
    };
    refused_load(blob.size() - 1, DRR_ERR_TRUNCATED, "one byte of payload short");
    refused_load(blob.size() + 1, DRR_ERR_FORMAT, "one byte past the payload");
    refused_load(blob.size() + DRR_SLAB_ALIGNMENT, DRR_ERR_FORMAT, "an alignment's worth past the payload");
    // The exact length loads, and renders as the borrowed slab.
    REQUIRE(drr_slab_load_begin(loader.ctx(), 0, blob.size()) == DRR_OK);
    REQUIRE(drr_slab_load_chunk(loader.ctx(), 0, blob.data(), blob.size()) == DRR_OK);
    CHECK(drr_slab_load_end(loader.ctx(), 0) == DRR_OK);
    REQUIRE(drr_attach_slab(scene.ctx(), 0, blob.data(), blob.size()) == DRR_OK);
    CHECK(same_floats(loader.render(DRR_METHOD_LIGHTFIELD, identity), scene.render(DRR_METHOD_LIGHTFIELD, identity)));
}

TEST_CASE("Slice building: refusals leave the slice alone" * needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    Scene scene;
    const drr_slab_info info = scene.plan();
    std::vector<float> slice(slice_samples(info), sentinel);
    const auto untouched = [&] {
        return std::all_of(slice.begin(), slice.end(), [](float x) { return x == sentinel; });
    };
    CHECK(drr_slab_render_slice(scene.ctx(), &info, info.u.count, 0, slice.data(), slice.size()) == DRR_ERR_ARGUMENT);
    CHECK(drr_slab_render_slice(scene.ctx(), &info, 0, -1, slice.data(), slice.size()) == DRR_ERR_ARGUMENT);
    CHECK(drr_slab_render_slice(scene.ctx(), &info, 0, 0, slice.data(), slice.size() - 1) == DRR_ERR_MEMORY);
    CHECK(drr_slab_render_slice(scene.ctx(), &info, 0, 0, nullptr, slice.size()) == DRR_ERR_ARGUMENT);
    expect_refused(scene.mem, DRR_ERR_ARGUMENT, "NULL info",
                   [&] { return drr_slab_render_slice(scene.ctx(), nullptr, 0, 0, slice.data(), slice.size()); });
    CHECK(drr_ct_fingerprint(scene.ctx(), nullptr) == DRR_ERR_ARGUMENT);
    Setup other;
    other.other_ct = true;
    Scene other_ct(other);
    CHECK(drr_slab_render_slice(other_ct.ctx(), &info, 0, 0, slice.data(), slice.size()) == DRR_ERR_MISMATCH);
    drr_slab_info bad = info;
    bad.payload_bytes += 4;
    CHECK(drr_slab_render_slice(scene.ctx(), &bad, 0, 0, slice.data(), slice.size()) == DRR_ERR_FORMAT);
    CHECK(untouched());
    CHECK(drr_slab_render_slice(scene.ctx(), &info, info.u.count - 1, info.v.count - 1, slice.data(), slice.size()) ==
          DRR_OK);
    CHECK_FALSE(untouched());
}

TEST_CASE("Slab planning: refusals leave the output alone" * needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    Scene scene;
    drr_slab_info out;
    std::memset(&out, 0x5a, sizeof out);
    drr_slab_info before;
    std::memcpy(&before, &out, sizeof out);
    const auto plan = [&](const drr_search_space &search, double focal, double image, int32_t type, int view = 0) {
        return drr_slab_plan(scene.ctx(), view, &search, focal, image, type, &out);
    };
    drr_search_space reversed = search_space;
    std::swap(reversed.lo[4], reversed.hi[4]);
    CHECK(plan(reversed, focal_mm, image_mm, DRR_SLAB_F32) == DRR_ERR_ARGUMENT);
    CHECK(plan(search_space, 0.0, image_mm, DRR_SLAB_F32) == DRR_ERR_ARGUMENT);
    CHECK(plan(search_space, focal_mm, -image_mm, DRR_SLAB_F32) == DRR_ERR_ARGUMENT);
    CHECK(plan(search_space, focal_mm, 1e-6, DRR_SLAB_F32) == DRR_ERR_ARGUMENT);  // too many samples
    CHECK(plan(search_space, focal_mm, image_mm, 0) == DRR_ERR_ARGUMENT);
    for (double bad : {nan_value, inf_value}) {
        CAPTURE(bad);
        CHECK(plan(search_space, bad, image_mm, DRR_SLAB_F32) == DRR_ERR_NOT_FINITE);
        CHECK(plan(search_space, focal_mm, bad, DRR_SLAB_F32) == DRR_ERR_NOT_FINITE);
        for (int k = 0; k < 6; ++k) {
            CAPTURE(k);
            drr_search_space sick = search_space;
            sick.lo[k] = bad;
            CHECK(plan(sick, focal_mm, image_mm, DRR_SLAB_F32) == DRR_ERR_NOT_FINITE);
            sick = search_space;
            sick.hi[k] = bad;
            CHECK(plan(sick, focal_mm, image_mm, DRR_SLAB_F32) == DRR_ERR_NOT_FINITE);
        }
    }
    CHECK(plan(search_space, focal_mm, image_mm, DRR_SLAB_U16 + 1) == DRR_ERR_ARGUMENT);
    CHECK(plan(search_space, focal_mm, image_mm, DRR_SLAB_F32, 1) == DRR_ERR_CAPACITY);
    CHECK(plan(search_space, focal_mm, image_mm, DRR_SLAB_F32, -1) == DRR_ERR_ARGUMENT);
    // Moving the CT 290 mm towards a source 300 mm from the isocentre puts it past the source.
    drr_search_space towards_source = search_space;
    towards_source.hi[5] = sad_mm - 10.0;
    CHECK(plan(towards_source, focal_mm, image_mm, DRR_SLAB_F32) == DRR_ERR_GEOMETRY);
    CHECK(std::memcmp(&out, &before, sizeof out) == 0);
    CHECK(drr_slab_plan(scene.ctx(), 0, nullptr, focal_mm, image_mm, DRR_SLAB_F32, &out) == DRR_ERR_ARGUMENT);
    CHECK(drr_slab_plan(scene.ctx(), 0, &search_space, focal_mm, image_mm, DRR_SLAB_F32, nullptr) == DRR_ERR_ARGUMENT);

    uint64_t sum = 0;
    CHECK(drr_slab_checksum(nullptr, 0, &sum) == DRR_OK);
    CHECK(drr_slab_checksum(nullptr, 1, &sum) == DRR_ERR_ARGUMENT);
    CHECK(drr_slab_checksum(&out, sizeof out, nullptr) == DRR_ERR_ARGUMENT);
}

// The header-size field (bytes 12..15) is checked after the header checksum, so a corrupt
// byte there reads as corrupt, as anywhere else in the header (it once read as "not a slab").
TEST_CASE("A corrupt byte in the header-size field is a checksum error, as in the rest of the header" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    Scene scene;
    const Slab slab = build_slab(scene);
    for (std::size_t at = 12; at < 16; ++at) {
        CAPTURE(at);
        const Blob bad = with_byte_flipped(slab.blob, at);
        drr_slab_info info;
        CHECK(drr_slab_read_header(bad.data(), bad.size(), &info) == DRR_ERR_CHECKSUM);
        CHECK(drr_attach_slab(scene.ctx(), 0, bad.data(), bad.size()) == DRR_ERR_CHECKSUM);
    }
}

// Headers and payloads that a checksum cannot catch, because a sick tool wrote them so.
TEST_CASE("Slab checks beyond the checksum: scales, slice and shard sizes, and sample values" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    Scene scene;
    const Slab slab = build_slab(scene);
    std::vector<unsigned char> header(DRR_SLAB_HEADER_BYTES);
    const auto written = [&](drr_slab_info info) { return drr_slab_write_header(&info, header.data(), header.size()); };

    drr_slab_info info = slab.info;
    info.value_type = DRR_SLAB_U16;
    info.payload_bytes = slab.info.payload_bytes / 2;
    // The kernels multiply by a float; 65535 units must stay a line integral (found by fuzzing: a
    // scale of 3.2e38, a normal float, rendered infinities).
    for (double scale : {1e-300, 1e300, 0.0, -1.0, 3.18e38, std::nextafter(DRR_MAX_LINE_INTEGRAL / 65535.0, 1e9)}) {
        CAPTURE(scale);
        info.scale = scale;
        CHECK(written(info) == DRR_ERR_FORMAT);
    }
    info.scale = DRR_MAX_LINE_INTEGRAL / 65535.0 * (1.0 - 1e-12);
    CHECK(written(info) == DRR_OK);
    info.scale = 1e-4;
    CHECK(written(info) == DRR_OK);

    // A slice is one image: s.count * t.count beyond a detector's worth of pixels is refused,
    // whatever the payload (its byte count would wrap a 32-bit size_t).
    info = slab.info;
    info.s.count = 65536;
    info.t.count = 65537;
    info.u.count = info.v.count = 2;
    info.payload_bytes = uint64_t(4) * 65536 * 65537 * 4;
    CHECK(written(info) == DRR_ERR_FORMAT);

    // Shards: at most 65536, and never more samples than a whole slab may have.
    info = slab.info;
    info.shard_count = 65537;
    info.shard_index = 0;
    CHECK(written(info) == DRR_ERR_FORMAT);

    // Samples must be finite and >= 0: a NaN, an infinity or a negative value in an F32 payload
    // with a valid checksum is refused.
    std::vector<float> samples(slab.samples(), slab.samples() + slab_samples(slab.info));
    for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), -0.5f,
                      std::nextafter(float(DRR_MAX_LINE_INTEGRAL), 1e30f), 3.0e38f}) {
        CAPTURE(bad);
        std::vector<float> sick = samples;
        sick[sick.size() / 3] = bad;
        const Slab made = make_slab(slab.info, sick.data(), sick.size() * sizeof(float));
        CHECK(drr_attach_slab(scene.ctx(), 0, made.blob.data(), made.blob.size()) == DRR_ERR_FORMAT);
    }
    std::vector<float> signed_zero = samples;
    signed_zero[7] = -0.0f;
    const Slab zero = make_slab(slab.info, signed_zero.data(), signed_zero.size() * sizeof(float));
    CHECK(drr_attach_slab(scene.ctx(), 0, zero.blob.data(), zero.blob.size()) == DRR_OK);

    // F16: an infinity in the payload is refused, and the encoder will not write one.
    drr_slab_info half = slab.info;
    half.value_type = DRR_SLAB_F16;
    half.payload_bytes = slab.info.payload_bytes / 2;
    std::vector<uint16_t> halves(samples.size());
    REQUIRE(drr_slab_encode_values(samples.data(), samples.size(), DRR_SLAB_F16, 1.0, halves.data()) == DRR_OK);
    halves[halves.size() / 2] = 0x7c00;
    const Slab infinite = make_slab(half, halves.data(), halves.size() * sizeof(uint16_t));
    CHECK(drr_attach_slab(scene.ctx(), 0, infinite.blob.data(), infinite.blob.size()) == DRR_ERR_FORMAT);
    const float too_big = 70000.0f;
    uint16_t out = 0x1234;
    CHECK(drr_slab_encode_values(&too_big, 1, DRR_SLAB_F16, 1.0, &out) == DRR_ERR_RANGE);
    CHECK(out == 0x1234);
    const float beyond = std::nextafter(float(DRR_MAX_LINE_INTEGRAL), 1e30f);
    float f32_out = 1.0f;
    CHECK(drr_slab_encode_values(&beyond, 1, DRR_SLAB_F32, 1.0, &f32_out) == DRR_ERR_RANGE);
    CHECK(f32_out == 1.0f);
}

TEST_CASE("Encoding slab values: each bad value or scale has its own status, and the output stays untouched" *
          needs(DRR_FEATURE_LIGHTFIELD)) {
    const float nan_float = std::numeric_limits<float>::quiet_NaN();
    const float inf_float = std::numeric_limits<float>::infinity();
    // The bad value comes last: nothing may be written before it is found.
    const auto refused = [](float bad, int32_t type, double scale, drr_status expected) {
        CAPTURE(bad);
        CAPTURE(type);
        CAPTURE(scale);
        const float values[3] = {1.0f, 2.0f, bad};
        Unwritten<std::array<unsigned char, sizeof values>> out;
        CHECK(drr_slab_encode_values(values, 3, type, scale, out.value.data()) == expected);
        CHECK_FALSE(out.written());
    };
    for (int32_t type : {DRR_SLAB_F32, DRR_SLAB_F16, DRR_SLAB_U16}) {
        refused(nan_float, type, 1e-3, DRR_ERR_NOT_FINITE);
        refused(inf_float, type, 1e-3, DRR_ERR_NOT_FINITE);
        refused(-0.5f, type, 1e-3, DRR_ERR_ARGUMENT);
        refused(-inf_float, type, 1e-3, DRR_ERR_NOT_FINITE);
    }
    // A U16 scale: finite (DRR_ERR_NOT_FINITE) and > 0 (DRR_ERR_ARGUMENT); the other types ignore it.
    for (double scale : {nan_value, inf_value, -inf_value}) refused(3.0f, DRR_SLAB_U16, scale, DRR_ERR_NOT_FINITE);
    for (double scale : {0.0, -1e-3}) refused(3.0f, DRR_SLAB_U16, scale, DRR_ERR_ARGUMENT);
    refused(3.0f, DRR_SLAB_U16, 1e-5, DRR_ERR_RANGE);  // 300000 units
    for (int32_t type : {0, DRR_SLAB_U16 + 1}) refused(3.0f, type, 1.0, DRR_ERR_ARGUMENT);
    const float value = 3.0f;
    uint16_t out = 0;
    CHECK(drr_slab_encode_values(&value, 1, DRR_SLAB_F16, nan_value, &out) == DRR_OK);
    CHECK(out == to_half(value));
    CHECK(drr_slab_encode_values(&value, 1, DRR_SLAB_U16, 1e-3, &out) == DRR_OK);
    CHECK(out == 3000);
    // NULL arrays: only for no values.
    CHECK(drr_slab_encode_values(nullptr, 1, DRR_SLAB_F32, 1.0, &out) == DRR_ERR_ARGUMENT);
    CHECK(drr_slab_encode_values(&value, 1, DRR_SLAB_F32, 1.0, nullptr) == DRR_ERR_ARGUMENT);
    CHECK(out == 3000);
    CHECK(drr_slab_encode_values(nullptr, 0, DRR_SLAB_F32, 1.0, nullptr) == DRR_OK);
}
