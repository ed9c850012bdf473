// SPDX-License-Identifier: Apache-2.0
// The slab header's accuracy record through drr.h alone: written and read back field for field,
// absent in a header written without one, no change to what the slab renders, and each bad record
// refused with its own status, leaving the header and the output alone.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "slab_support.hpp"

using namespace drr::test;
using namespace drr::test::lightfield;

namespace {

constexpr std::size_t record_offset = 640;  // drr.h: bytes 640-791

drr_slab_accuracy blank() {
    drr_slab_accuracy a{};
    a.struct_size = sizeof a;
    return a;
}

// A record as drr-slab writes one: figures that obey every rule of drr.h.
drr_slab_accuracy measured() {
    drr_slab_accuracy a = blank();
    a.poses = 40;
    a.seed = 7;
    a.reference_method = DRR_METHOD_SIDDON;
    a.fit_supersample = 2;
    a.psnr_median_db = 46.5;
    a.psnr_worst_db = 43.25;
    a.rmse_median = 0.0175;
    a.rmse_worst = 0.025;
    a.max_abs_error = 0.5;
    a.edge_threshold = 0.0625;
    a.top_bone_edge = 0.75;
    a.top_skin_edge = 0.125;
    a.top_elsewhere = 0.125;
    a.area_bone_edge = 0.1;
    a.area_skin_edge = 0.05;
    a.area_elsewhere = 0.85;
    a.target_psnr_db = 45.0;
    a.target_worst_psnr_db = 43.0;
    a.target_max_error = 0.0;
    return a;
}

bool same_record(const drr_slab_accuracy &a, const drr_slab_accuracy &b) {
    return a.struct_size == b.struct_size && a.poses == b.poses && a.seed == b.seed &&
           a.reference_method == b.reference_method && a.fit_supersample == b.fit_supersample && same_bits(a.psnr_median_db, b.psnr_median_db) &&
           same_bits(a.psnr_worst_db, b.psnr_worst_db) && same_bits(a.rmse_median, b.rmse_median) &&
           same_bits(a.rmse_worst, b.rmse_worst) && same_bits(a.max_abs_error, b.max_abs_error) &&
           same_bits(a.edge_threshold, b.edge_threshold) && same_bits(a.top_bone_edge, b.top_bone_edge) &&
           same_bits(a.top_skin_edge, b.top_skin_edge) && same_bits(a.top_elsewhere, b.top_elsewhere) &&
           same_bits(a.area_bone_edge, b.area_bone_edge) && same_bits(a.area_skin_edge, b.area_skin_edge) &&
           same_bits(a.area_elsewhere, b.area_elsewhere) && same_bits(a.target_psnr_db, b.target_psnr_db) &&
           same_bits(a.target_worst_psnr_db, b.target_worst_psnr_db) &&
           same_bits(a.target_max_error, b.target_max_error);
}

drr_status read_record(const unsigned char *header, std::size_t bytes, drr_slab_accuracy *out) {
    return drr_slab_read_accuracy(header, bytes, out);
}

// The header's checksum made right after a test changed its bytes: what a sick tool would write.
void reseal(std::vector<unsigned char> &header) {
    uint64_t sum = 0;
    REQUIRE(drr_slab_checksum(header.data(), DRR_SLAB_HEADER_BYTES - 8, &sum) == DRR_OK);
    for (std::size_t b = 0; b < 8; ++b) header[DRR_SLAB_HEADER_BYTES - 8 + b] = uint8_t(sum >> (8 * b));
}

}  // namespace

TEST_CASE("Accuracy record: read back as written, absent when never written, and no change to the slab's images" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    Scene scene;
    Slab slab = build_slab(scene);
    const std::vector<unsigned char> plain(slab.blob.data(), slab.blob.data() + DRR_SLAB_HEADER_BYTES);
    REQUIRE(drr_attach_slab(scene.ctx(), 0, slab.blob.data(), slab.blob.size()) == DRR_OK);
    const std::vector<float> before = scene.render(DRR_METHOD_LIGHTFIELD, inside_poses[0]);
    REQUIRE(drr_detach_slab(scene.ctx(), 0) == DRR_OK);

    // A header written without a record: not measured, every field 0.
    drr_slab_accuracy out = measured();
    REQUIRE(read_record(plain.data(), plain.size(), &out) == DRR_OK);
    CHECK(same_record(out, blank()));

    const drr_slab_accuracy written = measured();
    REQUIRE(drr_slab_write_accuracy(&written, slab.blob.data(), DRR_SLAB_HEADER_BYTES) == DRR_OK);
    // Only the record's bytes and the checksum changed.
    for (std::size_t i = 0; i < DRR_SLAB_HEADER_BYTES; ++i) {
        const bool record = i >= record_offset && i < record_offset + 152;
        const bool checksum = i >= DRR_SLAB_HEADER_BYTES - 8;
        if (!record && !checksum) REQUIRE(slab.blob.data()[i] == plain[i]);
    }
    CHECK(std::memcmp(slab.blob.data() + record_offset, "DRR-ACCU", 8) == 0);
    out = blank();
    REQUIRE(read_record(slab.blob.data(), DRR_SLAB_HEADER_BYTES, &out) == DRR_OK);
    CHECK(same_record(out, written));
    // The header reads as before, and the slab attaches and renders the same bits.
    drr_slab_info info;
    REQUIRE(drr_slab_read_header(slab.blob.data(), DRR_SLAB_HEADER_BYTES, &info) == DRR_OK);
    check_same_info(info, slab.info);
    REQUIRE(drr_attach_slab(scene.ctx(), 0, slab.blob.data(), slab.blob.size()) == DRR_OK);
    CHECK(same_floats(scene.render(DRR_METHOD_LIGHTFIELD, inside_poses[0]), before));
    REQUIRE(drr_detach_slab(scene.ctx(), 0) == DRR_OK);

    // A PSNR of +infinity (a light field exact at every pose) is a record too.
    drr_slab_accuracy exact = measured();
    exact.psnr_median_db = exact.psnr_worst_db = std::numeric_limits<double>::infinity();
    exact.rmse_median = exact.rmse_worst = exact.max_abs_error = 0.0;
    exact.top_bone_edge = exact.top_skin_edge = exact.top_elsewhere = 0.0;
    REQUIRE(drr_slab_write_accuracy(&exact, slab.blob.data(), DRR_SLAB_HEADER_BYTES) == DRR_OK);
    REQUIRE(read_record(slab.blob.data(), DRR_SLAB_HEADER_BYTES, &out) == DRR_OK);
    CHECK(same_record(out, exact));

    // poses 0 removes the record: the header is the plain one again, byte for byte.
    const drr_slab_accuracy none = blank();
    REQUIRE(drr_slab_write_accuracy(&none, slab.blob.data(), DRR_SLAB_HEADER_BYTES) == DRR_OK);
    CHECK(std::memcmp(slab.blob.data(), plain.data(), DRR_SLAB_HEADER_BYTES) == 0);
}

TEST_CASE("Accuracy record: each bad record or call has its own status, and leaves header and output alone" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    Scene scene;
    const Slab slab = build_slab(scene);
    std::vector<unsigned char> header(slab.blob.data(), slab.blob.data() + DRR_SLAB_HEADER_BYTES);
    const drr_slab_accuracy good = measured();
    REQUIRE(drr_slab_write_accuracy(&good, header.data(), header.size()) == DRR_OK);

    SUBCASE("writing") {
        const std::vector<unsigned char> kept = header;
        const auto refused = [&](const drr_slab_accuracy &a, drr_status expected, const char *what) {
            std::vector<unsigned char> bytes = kept;
            const drr_status got = drr_slab_write_accuracy(&a, bytes.data(), bytes.size());
            CHECK_MESSAGE(got == expected, what, ": got ", drr_status_string(got));
            CHECK_MESSAGE(bytes == kept, what, ": header changed");
        };
        const auto bad = [&](const char *what, auto change) {
            drr_slab_accuracy a = good;
            change(a);
            refused(a, DRR_ERR_FORMAT, what);
        };
        drr_slab_accuracy a = good;
        a.struct_size -= 8;
        refused(a, DRR_ERR_ARGUMENT, "struct_size");
        bad("poses < 0", [](drr_slab_accuracy &r) { r.poses = -1; });
        bad("poses beyond 2^20", [](drr_slab_accuracy &r) { r.poses = (1 << 20) + 1; });
        bad("unmeasured with figures", [](drr_slab_accuracy &r) { r.poses = 0; });
        bad("reference method", [](drr_slab_accuracy &r) { r.reference_method = DRR_METHOD_LIGHTFIELD; });
        bad("fit from 1 finer slice", [](drr_slab_accuracy &r) { r.fit_supersample = 1; });
        bad("fit beyond 16", [](drr_slab_accuracy &r) { r.fit_supersample = 17; });
        bad("NaN PSNR", [](drr_slab_accuracy &r) { r.psnr_median_db = std::nan(""); });
        bad("worst above median", [](drr_slab_accuracy &r) { r.psnr_worst_db = r.psnr_median_db + 1.0; });
        bad("negative RMSE", [](drr_slab_accuracy &r) { r.rmse_median = -0.01; });
        bad("worst RMSE below median", [](drr_slab_accuracy &r) { r.rmse_worst = r.rmse_median / 2; });
        bad("largest error below RMSE", [](drr_slab_accuracy &r) { r.max_abs_error = r.rmse_worst / 2; });
        bad("infinite RMSE", [](drr_slab_accuracy &r) { r.rmse_worst = INFINITY; });
        bad("exact but an RMSE", [](drr_slab_accuracy &r) { r.psnr_median_db = r.psnr_worst_db = INFINITY; });
        bad("no error but a finite PSNR", [](drr_slab_accuracy &r) {
            r.rmse_median = r.rmse_worst = r.max_abs_error = 0.0;
            r.top_bone_edge = r.top_skin_edge = r.top_elsewhere = 0.0;
        });
        bad("infinite largest error", [](drr_slab_accuracy &r) { r.max_abs_error = INFINITY; });
        bad("infinite edge threshold", [](drr_slab_accuracy &r) { r.edge_threshold = INFINITY; });
        bad("negative edge threshold", [](drr_slab_accuracy &r) { r.edge_threshold = -1.0; });
        bad("shares not summing to 1", [](drr_slab_accuracy &r) { r.top_elsewhere = 0.5; });
        bad("a share above 1", [](drr_slab_accuracy &r) {
            r.area_bone_edge = 1.5;
            r.area_elsewhere = -0.55;
        });
        bad("no pixels", [](drr_slab_accuracy &r) { r.area_bone_edge = r.area_skin_edge = r.area_elsewhere = 0.0; });
        bad("negative target", [](drr_slab_accuracy &r) { r.target_psnr_db = -45.0; });
        bad("NaN target", [](drr_slab_accuracy &r) { r.target_max_error = std::nan(""); });
        bad("infinite target", [](drr_slab_accuracy &r) { r.target_worst_psnr_db = INFINITY; });

        std::vector<unsigned char> bytes = kept;
        CHECK(drr_slab_write_accuracy(nullptr, bytes.data(), bytes.size()) == DRR_ERR_ARGUMENT);
        CHECK(drr_slab_write_accuracy(&good, nullptr, bytes.size()) == DRR_ERR_ARGUMENT);
        CHECK(drr_slab_write_accuracy(&good, bytes.data(), bytes.size() - 1) == DRR_ERR_MEMORY);
        bytes[300] ^= 0x10;  // a corrupt header is not written into
        const std::vector<unsigned char> corrupt = bytes;
        CHECK(drr_slab_write_accuracy(&good, bytes.data(), bytes.size()) == DRR_ERR_CHECKSUM);
        CHECK(bytes == corrupt);
        bytes = kept;
        bytes[0] ^= 0x01;
        CHECK(drr_slab_write_accuracy(&good, bytes.data(), bytes.size()) == DRR_ERR_FORMAT);
    }
    SUBCASE("reading") {
        const auto refused = [&](const std::vector<unsigned char> &bytes, drr_status expected, const char *what,
                                 uint32_t struct_size = sizeof(drr_slab_accuracy)) {
            drr_slab_accuracy out = blank();
            out.struct_size = struct_size;
            out.poses = 99;
            const drr_status got = read_record(bytes.data(), bytes.size(), &out);
            CHECK_MESSAGE(got == expected, what, ": got ", drr_status_string(got));
            CHECK_MESSAGE(out.poses == 99, what, ": *out written");
        };
        refused(header, DRR_ERR_ARGUMENT, "struct_size", sizeof(drr_slab_accuracy) - 8);
        CHECK(read_record(header.data(), header.size(), nullptr) == DRR_ERR_ARGUMENT);
        refused(std::vector<unsigned char>(header.begin(), header.end() - 1), DRR_ERR_TRUNCATED, "short");
        std::vector<unsigned char> bad = header;
        bad[700] ^= 0x10;
        refused(bad, DRR_ERR_CHECKSUM, "a record byte, checksum not made right");
        // Made right by a sick tool, what the record's own checks catch:
        bad = header;
        bad[record_offset + 8] = 2;  // record version 2
        reseal(bad);
        refused(bad, DRR_ERR_VERSION, "record version");
        bad = header;
        bad[record_offset + 12] ^= 0x01;  // record size
        reseal(bad);
        refused(bad, DRR_ERR_FORMAT, "record size");
        bad = header;
        const double nan = std::nan("");
        std::memcpy(bad.data() + record_offset + 32, &nan, 8);  // psnr_median_db
        reseal(bad);
        refused(bad, DRR_ERR_FORMAT, "NaN PSNR");
        bad = header;
        bad[record_offset] ^= 0x01;  // the tag gone, the figures left
        reseal(bad);
        refused(bad, DRR_ERR_FORMAT, "figures without a tag");
        // The header reads as before whatever the record holds: an older library attaches it.
        drr_slab_info info;
        CHECK(drr_slab_read_header(bad.data(), bad.size(), &info) == DRR_OK);
    }
}
