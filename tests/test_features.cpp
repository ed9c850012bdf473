// SPDX-License-Identifier: Apache-2.0
// Feature-trimmed builds (CMake DRR_WITH_* options): the library says what it holds, refuses
// configurations that ask for more, and answers every call of a feature it left out with
// DRR_ERR_UNSUPPORTED, changing neither its outputs nor the context. In a full build the refusal
// cases have nothing to refuse; toolchain/features.sh runs this suite in the trimmed builds.
#include <doctest/doctest.h>

#include <cstring>
#include <string>
#include <vector>

#include "api_support.hpp"

using namespace drr::test;

namespace {

constexpr uint32_t all_features =
    DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR | DRR_FEATURE_LIGHTFIELD | DRR_FEATURE_REGISTRATION;
constexpr float sentinel = 12345.5f;

const char *feature_name(uint32_t feature) {
    return feature == DRR_FEATURE_SIDDON       ? "siddon"
           : feature == DRR_FEATURE_TRILINEAR  ? "trilinear"
           : feature == DRR_FEATURE_LIGHTFIELD ? "lightfield"
                                               : "registration";
}

// A context with every feature of this build, a volume and view 0 set.
struct BuildScene {
    static constexpr int n = 16;
    std::vector<int16_t> voxels = textured_phantom(n);
    drr_config cfg = scene_config();
    ContextMemory mem{cfg};
    drr_view view{};

    static drr_config scene_config() {
        drr_config c = make_config(1, 1, 8, 8, drr_compiled_features());
        if (compiled(DRR_FEATURE_LIGHTFIELD)) c.slab_buffer_bytes = 4096;
        return c;
    }
    BuildScene() {
        const drr_volume vol = describe_volume(n, 2.0, DRR_VOXEL_I16_HU, voxels.data());
        REQUIRE(drr_set_volume(mem.ctx, &vol, origin_point()) == DRR_OK);
        REQUIRE(drr_view_from_gantry(500.0, 700.0, 0.0, 8, 8, 2.0, &view) == DRR_OK);
        REQUIRE(drr_set_view(mem.ctx, 0, &view) == DRR_OK);
    }
};

}  // namespace

TEST_CASE("drr_compiled_features() is what the build was configured with") {
    CHECK(drr_compiled_features() == DRR_EXPECTED_FEATURES);
    CHECK((drr_compiled_features() & ~all_features) == 0);
    // At least one way to render (CMake refuses a build without).
    CHECK(first_render_feature() != 0);
}

TEST_CASE("A configuration that asks for a feature left out is refused: size 0, DRR_ERR_UNSUPPORTED") {
    const uint32_t base = first_render_feature();
    for (uint32_t feature :
         {DRR_FEATURE_SIDDON, DRR_FEATURE_TRILINEAR, DRR_FEATURE_LIGHTFIELD, DRR_FEATURE_REGISTRATION}) {
        CAPTURE(std::string(feature_name(feature)));
        const drr_config cfg = make_config(1, 1, 8, 8, base | feature);
        const size_t size = drr_context_size(&cfg);
        if (compiled(feature)) {
            CHECK(size > 0);
            continue;
        }
        CHECK(size == 0);
        // Enough aligned memory for any of these configurations: init must refuse for the feature.
        const drr_config plain = make_config(1, 1, 8, 8, base);
        std::vector<unsigned char> storage(drr_context_size(&plain) + (1u << 20) + 64);
        unsigned char *aligned = storage.data() + (64 - reinterpret_cast<uintptr_t>(storage.data()) % 64) % 64;
        std::memset(aligned, 0x5A, storage.size() - 64);
        drr_context *const untouched = reinterpret_cast<drr_context *>(0x1234);
        drr_context *ctx = untouched;
        CHECK(drr_context_init(aligned, storage.size() - 64, &cfg, &ctx) == DRR_ERR_UNSUPPORTED);
        CHECK(ctx == untouched);
        CHECK(aligned[0] == 0x5A);
    }
}

TEST_CASE("A method left out renders nothing: DRR_ERR_UNSUPPORTED, image and context untouched") {
    BuildScene scene;
    const drr_pose pose{1.0, -2.0, 0.5, 1.0, 0.0, -1.0};
    for (uint32_t feature : {DRR_FEATURE_SIDDON, DRR_FEATURE_TRILINEAR, DRR_FEATURE_LIGHTFIELD}) {
        if (compiled(feature)) continue;
        CAPTURE(std::string(feature_name(feature)));
        std::vector<float> image(64, sentinel);
        expect_refused(scene.mem, DRR_ERR_UNSUPPORTED, "render", [&] {
            return drr_render(scene.mem.ctx, 0, method_of(feature), &pose, image.data(), image.size());
        });
        for (float p : image) CHECK(p == sentinel);
    }
}

TEST_CASE("Without light fields every slab call is DRR_ERR_UNSUPPORTED and writes nothing" *
          doctest::skip(compiled(DRR_FEATURE_LIGHTFIELD))) {
    BuildScene scene;
    drr_context *ctx = scene.mem.ctx;
    // Arguments that a build with light fields would accept or check further: only the feature is missing.
    alignas(DRR_SLAB_ALIGNMENT) unsigned char blob[DRR_SLAB_HEADER_BYTES + 64];
    std::memset(blob, 0x3C, sizeof blob);
    std::memcpy(blob, "DRR-SLAB", 8);
    const std::vector<unsigned char> blob_before(blob, blob + sizeof blob);
    const float values[4] = {0.0f, 1.0f, 2.0f, 3.0f};
    drr_slab_info info;
    std::memset(&info, 0, sizeof info);
    info.version = DRR_SLAB_FORMAT_VERSION;
    info.value_type = DRR_SLAB_F32;
    const drr_search_space search = {{-1, -1, -1, -1, -1, -1}, {1, 1, 1, 1, 1, 1}};

    Unwritten<uint64_t> checksum;
    CHECK(drr_slab_checksum(blob, sizeof blob, &checksum.value) == DRR_ERR_UNSUPPORTED);
    CHECK_FALSE(checksum.written());
    Unwritten<unsigned char[16]> encoded;
    CHECK(drr_slab_encode_values(values, 4, DRR_SLAB_F32, 1.0, encoded.value) == DRR_ERR_UNSUPPORTED);
    CHECK_FALSE(encoded.written());
    Unwritten<unsigned char[DRR_SLAB_HEADER_BYTES]> header;
    CHECK(drr_slab_write_header(&info, header.value, sizeof header.value) == DRR_ERR_UNSUPPORTED);
    CHECK_FALSE(header.written());
    Unwritten<drr_slab_info> read;
    CHECK(drr_slab_read_header(blob, sizeof blob, &read.value) == DRR_ERR_UNSUPPORTED);
    CHECK_FALSE(read.written());
    drr_slab_accuracy accuracy{};
    accuracy.struct_size = sizeof accuracy;
    const drr_slab_accuracy accuracy_before = accuracy;
    CHECK(drr_slab_read_accuracy(blob, sizeof blob, &accuracy) == DRR_ERR_UNSUPPORTED);
    CHECK(std::memcmp(&accuracy, &accuracy_before, sizeof accuracy) == 0);
    CHECK(drr_slab_write_accuracy(&accuracy, blob, sizeof blob) == DRR_ERR_UNSUPPORTED);

    Unwritten<uint64_t> fingerprint;
    // As a full build answers a context configured without light fields: the pointer first.
    expect_refused(scene.mem, DRR_ERR_ARGUMENT, "fingerprint to NULL",
                   [&] { return drr_ct_fingerprint(ctx, nullptr); });
    expect_refused(scene.mem, DRR_ERR_UNSUPPORTED, "fingerprint",
                   [&] { return drr_ct_fingerprint(ctx, &fingerprint.value); });
    CHECK_FALSE(fingerprint.written());
    Unwritten<drr_slab_info> planned;
    expect_refused(scene.mem, DRR_ERR_UNSUPPORTED, "plan",
                   [&] { return drr_slab_plan(ctx, 0, &search, 20.0, 2.0, DRR_SLAB_U16, &planned.value); });
    CHECK_FALSE(planned.written());
    std::vector<float> slice(64, sentinel);
    expect_refused(scene.mem, DRR_ERR_UNSUPPORTED, "slice",
                   [&] { return drr_slab_render_slice(ctx, &info, 0, 0, slice.data(), slice.size()); });
    for (float p : slice) CHECK(p == sentinel);
    expect_refused(scene.mem, DRR_ERR_UNSUPPORTED, "attach",
                   [&] { return drr_attach_slab(ctx, 0, blob, sizeof blob); });
    expect_refused(scene.mem, DRR_ERR_UNSUPPORTED, "load begin",
                   [&] { return drr_slab_load_begin(ctx, 0, sizeof blob); });
    expect_refused(scene.mem, DRR_ERR_UNSUPPORTED, "load chunk",
                   [&] { return drr_slab_load_chunk(ctx, 0, blob, sizeof blob); });
    expect_refused(scene.mem, DRR_ERR_UNSUPPORTED, "load end", [&] { return drr_slab_load_end(ctx, 0); });
    expect_refused(scene.mem, DRR_ERR_UNSUPPORTED, "detach", [&] { return drr_detach_slab(ctx, 0); });
    CHECK(std::vector<unsigned char>(blob, blob + sizeof blob) == blob_before);
}

TEST_CASE("Without registration drr_register is DRR_ERR_UNSUPPORTED and writes nothing" *
          doctest::skip(compiled(DRR_FEATURE_REGISTRATION))) {
    BuildScene scene;
    const std::vector<float> radiograph(64, 1.0f);
    const float *radiographs[1] = {radiograph.data()};
    drr_register_params params;
    std::memset(&params, 0, sizeof params);
    params.struct_size = sizeof params;
    params.measure = DRR_MEASURE_NCC;
    params.method = method_of(first_render_feature());
    params.views = 1;
    params.optimizer = DRR_OPTIMIZER_BEST_NEIGHBOUR;
    params.levels = 1;
    params.max_evaluations = 10;
    for (int k = 0; k < 6; ++k) {
        params.search.lo[k] = -1.0;
        params.search.hi[k] = 1.0;
        params.initial_step[k] = 0.5;
        params.final_step[k] = 0.1;
    }
    const drr_pose start{};
    Unwritten<drr_register_result> result;
    expect_refused(scene.mem, DRR_ERR_UNSUPPORTED, "register",
                   [&] { return drr_register(scene.mem.ctx, radiographs, &params, &start, &result.value); });
    CHECK_FALSE(result.written());
}
