// SPDX-License-Identifier: Apache-2.0
// Every bad input of DESIGN.md's error list gets its own status, and a failing call changes
// neither its outputs nor the context.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "api_support.hpp"

using namespace drr::test;

namespace {

constexpr float sentinel = 12345.5f;

// A context with a volume and view 0 set, ready to render; view 1 is never set.
struct Scene {
    static constexpr int n = 16;
    std::vector<int16_t> voxels = textured_phantom(n);
    drr_config cfg = make_config(2, 2, 20, 10, DRR_FEATURE_SIDDON);
    ContextMemory mem{cfg};
    drr_volume vol = describe_volume(n, 2.0, DRR_VOXEL_I16_HU, voxels.data());
    drr_view view{};
    drr_pose pose{1.0, 2.0, 3.0, 1.0, -1.0, 2.0};

    Scene() {
        REQUIRE(drr_set_volume(mem.ctx, &vol, origin_point()) == DRR_OK);
        REQUIRE(drr_view_from_gantry(500.0, 700.0, 20.0, 20, 10, 2.0, &view) == DRR_OK);
        REQUIRE(drr_set_view(mem.ctx, 0, &view) == DRR_OK);
    }
    std::vector<float> render_ok() {
        std::vector<float> image(200);
        REQUIRE(drr_render(mem.ctx, 0, DRR_METHOD_SIDDON, &pose, image.data(), image.size()) == DRR_OK);
        return image;
    }
};

drr_view gantry_view(int cols, int rows) {
    drr_view v;
    REQUIRE(drr_view_from_gantry(500.0, 700.0, 20.0, cols, rows, 2.0, &v) == DRR_OK);
    return v;
}

}  // namespace

TEST_CASE("drr_context_size is 0 for every invalid configuration") {
    CHECK(drr_context_size(nullptr) == 0);
    const drr_config good = make_config(2, 2, 64, 64, first_render_feature());
    CHECK(drr_context_size(&good) > 0);
    auto with = [&](auto change) {
        drr_config c = good;
        change(c);
        return drr_context_size(&c);
    };
    CHECK(with([](drr_config &c) { c.struct_size = sizeof(drr_config) - 8; }) == 0);
    CHECK(with([](drr_config &c) { c.threads = 0; }) == 0);
    CHECK(with([](drr_config &c) { c.threads = -3; }) == 0);
    CHECK(with([](drr_config &c) { c.threads = DRR_MAX_THREADS + 1; }) == 0);
    CHECK(with([](drr_config &c) { c.max_views = 0; }) == 0);
    CHECK(with([](drr_config &c) { c.max_views = DRR_MAX_VIEWS + 1; }) == 0);
    CHECK(with([](drr_config &c) { c.max_cols = 0; }) == 0);
    CHECK(with([](drr_config &c) { c.max_rows = -1; }) == 0);
    CHECK(with([](drr_config &c) { c.max_cols = DRR_MAX_DETECTOR_PIXELS + 1; }) == 0);
    CHECK(with([](drr_config &c) { c.features = 0; }) == 0);
    CHECK(with([](drr_config &c) { c.features = 1u << 20; }) == 0);
    CHECK(with([](drr_config &c) { c.trilinear_step_mm = nan_value; }) == 0);
    CHECK(with([](drr_config &c) { c.trilinear_step_mm = inf_value; }) == 0);
    CHECK(with([](drr_config &c) { c.trilinear_step_mm = -1.0; }) == 0);
    CHECK(with([](drr_config &c) { c.trilinear_step_mm = 1e-13; }) == 0);
    CHECK(with([](drr_config &c) { c.trilinear_step_mm = 0.5 * DRR_MIN_SPACING_MM; }) == 0);
    CHECK(with([](drr_config &c) { c.trilinear_step_mm = 1e300; }) == 0);
    CHECK(with([](drr_config &c) { c.trilinear_step_mm = DRR_MIN_SPACING_MM; }) > 0);
}

TEST_CASE("drr_context_init says why it refuses, and writes nothing") {
    const drr_config good = make_config(1, 1, 8, 8, first_render_feature());
    const size_t size = drr_context_size(&good);
    std::vector<unsigned char> storage(size + 128);
    unsigned char *aligned = storage.data() + (64 - reinterpret_cast<uintptr_t>(storage.data()) % 64) % 64;
    drr_context *const untouched = reinterpret_cast<drr_context *>(0x1234);
    drr_context *ctx = untouched;
    CHECK(drr_context_init(nullptr, size, &good, &ctx) == DRR_ERR_ARGUMENT);
    CHECK(drr_context_init(aligned, size, nullptr, &ctx) == DRR_ERR_ARGUMENT);
    CHECK(drr_context_init(aligned, size, &good, nullptr) == DRR_ERR_ARGUMENT);
    CHECK(drr_context_init(aligned + 8, size, &good, &ctx) == DRR_ERR_ALIGNMENT);
    CHECK(drr_context_init(aligned, size - 1, &good, &ctx) == DRR_ERR_MEMORY);
    CHECK(drr_context_init(aligned, 0, &good, &ctx) == DRR_ERR_MEMORY);
    drr_config bad = good;
    bad.struct_size = 4;
    CHECK(drr_context_init(aligned, size, &bad, &ctx) == DRR_ERR_ARGUMENT);
    bad = good;
    bad.threads = 0;
    CHECK(drr_context_init(aligned, size, &bad, &ctx) == DRR_ERR_ARGUMENT);
    bad = good;
    bad.trilinear_step_mm = nan_value;
    CHECK(drr_context_init(aligned, size, &bad, &ctx) == DRR_ERR_NOT_FINITE);
    CHECK(ctx == untouched);
    CHECK(drr_context_init(aligned, size, &good, &ctx) == DRR_OK);
    CHECK(ctx == reinterpret_cast<drr_context *>(aligned));
}

TEST_CASE("Calls on a missing or never-initialised context are out of order") {
    alignas(64) unsigned char garbage[4096];
    std::memset(garbage, 0xA5, sizeof garbage);
    auto *fake = reinterpret_cast<drr_context *>(garbage);
    const int16_t voxel = 0;
    drr_volume vol = describe_volume(1, 1.0, DRR_VOXEL_I16_HU, &voxel);
    drr_view view = gantry_view(4, 4);
    drr_pose pose{};
    float image[16];
    // Arguments that would pass the checks after the context's: only the context is wrong.
    const drr_search_space search = {{0, 0, 0, 0, 0, 0}, {1, 1, 1, 1, 1, 1}};
    drr_slab_info info;
    std::memset(&info, 0, sizeof info);
    info.version = DRR_SLAB_FORMAT_VERSION;
    alignas(DRR_SLAB_ALIGNMENT) unsigned char blob[DRR_SLAB_HEADER_BYTES] = {};
    drr_register_params params;
    std::memset(&params, 0, sizeof params);
    params.struct_size = sizeof params;
    const float *radiographs[1] = {image};
    for (drr_context *ctx : {static_cast<drr_context *>(nullptr), fake}) {
        CAPTURE(ctx);
        for (float &p : image) p = sentinel;
        CHECK(drr_set_volume(ctx, &vol, origin_point()) == DRR_ERR_STATE);
        CHECK(drr_set_view(ctx, 0, &view) == DRR_ERR_STATE);
        CHECK(drr_render(ctx, 0, DRR_METHOD_SIDDON, &pose, image, 16) == DRR_ERR_STATE);
        Unwritten<uint64_t> fingerprint;
        CHECK(drr_ct_fingerprint(ctx, &fingerprint.value) == DRR_ERR_STATE);
        CHECK_FALSE(fingerprint.written());
        Unwritten<drr_slab_info> planned;
        CHECK(drr_slab_plan(ctx, 0, &search, 8.0, 2.0, DRR_SLAB_F32, &planned.value) == DRR_ERR_STATE);
        CHECK_FALSE(planned.written());
        CHECK(drr_slab_render_slice(ctx, &info, 0, 0, image, 16) == DRR_ERR_STATE);
        CHECK(drr_attach_slab(ctx, 0, blob, sizeof blob) == DRR_ERR_STATE);
        CHECK(drr_slab_load_begin(ctx, 0, sizeof blob) == DRR_ERR_STATE);
        CHECK(drr_slab_load_chunk(ctx, 0, blob, sizeof blob) == DRR_ERR_STATE);
        CHECK(drr_slab_load_end(ctx, 0) == DRR_ERR_STATE);
        CHECK(drr_detach_slab(ctx, 0) == DRR_ERR_STATE);
        Unwritten<drr_register_result> result;
        CHECK(drr_register(ctx, radiographs, &params, &pose, &result.value) == DRR_ERR_STATE);
        CHECK_FALSE(result.written());
        for (float p : image) CHECK(p == sentinel);
        // Nor is the memory that merely looks like a context written.
        CHECK(std::all_of(std::begin(garbage), std::end(garbage), [](unsigned char b) { return b == 0xA5; }));
    }
    // A fresh context has neither volume nor view.
    const drr_config cfg = make_config(1, 1, 4, 4, first_render_feature());
    const int32_t method = method_of(first_render_feature());
    ContextMemory mem(cfg);
    for (float &p : image) p = sentinel;
    CHECK(drr_render(mem.ctx, 0, method, &pose, image, 16) == DRR_ERR_STATE);
    REQUIRE(drr_set_view(mem.ctx, 0, &view) == DRR_OK);
    CHECK(drr_render(mem.ctx, 0, method, &pose, image, 16) == DRR_ERR_STATE);
    for (float p : image) CHECK(p == sentinel);
}

TEST_CASE("drr_set_volume refuses bad volumes with their own status and keeps the old one" *
          needs(DRR_FEATURE_SIDDON)) {
    Scene scene;
    const std::vector<float> before = scene.render_ok();
    auto refuse = [&](drr_status expected, auto change, const char *what) {
        drr_volume v = scene.vol;
        double iso[3] = {0, 0, 0};
        change(v, iso);
        expect_refused(scene.mem, expected, what, [&] { return drr_set_volume(scene.mem.ctx, &v, iso); });
    };
    refuse(DRR_ERR_ARGUMENT, [](drr_volume &v, double *) { v.voxels = nullptr; }, "NULL voxels");
    refuse(
        DRR_ERR_ARGUMENT, [](drr_volume &v, double *) { v.struct_size = 96; }, "another struct size (0.4's)");
    refuse(DRR_ERR_ARGUMENT, [](drr_volume &v, double *) { v.dims[1] = 0; }, "zero dim");
    refuse(DRR_ERR_ARGUMENT, [](drr_volume &v, double *) { v.dims[2] = -4; }, "negative dim");
    refuse(DRR_ERR_ARGUMENT, [](drr_volume &v, double *) { v.spacing_mm[0] = 0.0; }, "zero spacing");
    refuse(DRR_ERR_ARGUMENT, [](drr_volume &v, double *) { v.spacing_mm[1] = -2.0; }, "negative spacing");
    refuse(DRR_ERR_NOT_FINITE, [](drr_volume &v, double *) { v.spacing_mm[2] = nan_value; }, "NaN spacing");
    refuse(DRR_ERR_NOT_FINITE, [](drr_volume &v, double *) { v.spacing_mm[2] = inf_value; }, "inf spacing");
    refuse(DRR_ERR_NOT_FINITE, [](drr_volume &v, double *) { v.origin_mm[0] = -inf_value; }, "inf origin");
    refuse(DRR_ERR_NOT_FINITE, [](drr_volume &v, double *) { v.origin_mm[1] = nan_value; }, "NaN origin");
    refuse(DRR_ERR_NOT_FINITE, [](drr_volume &, double *iso) { iso[1] = nan_value; }, "NaN isocentre");
    refuse(DRR_ERR_NOT_FINITE, [](drr_volume &, double *iso) { iso[2] = inf_value; }, "inf isocentre");
    refuse(DRR_ERR_ARGUMENT, [](drr_volume &v, double *) { v.voxel_type = 7; }, "unknown voxel type");
    refuse(DRR_ERR_ARGUMENT, [](drr_volume &v, double *) { v.spacing_mm[0] = 0.5 * DRR_MIN_SPACING_MM; },
           "spacing below the limit");
    refuse(DRR_ERR_ARGUMENT, [](drr_volume &v, double *) { v.origin_mm[2] = 2.0 * DRR_MAX_COORDINATE_MM; },
           "origin beyond the limit");
    refuse(DRR_ERR_ARGUMENT, [](drr_volume &v, double *) { v.spacing_mm[1] = 0.2 * DRR_MAX_COORDINATE_MM; },
           "volume reaching beyond the limit");
    refuse(DRR_ERR_ARGUMENT, [](drr_volume &, double *iso) { iso[0] = -1.5 * DRR_MAX_COORDINATE_MM; },
           "isocentre beyond the limit");
    refuse(DRR_ERR_ARGUMENT, [](drr_volume &v, double *) { v.mu_water_per_mm = -0.02; }, "negative mu water");
    refuse(DRR_ERR_NOT_FINITE, [](drr_volume &v, double *) { v.mu_water_per_mm = nan_value; }, "NaN mu water");
    refuse(DRR_ERR_NOT_FINITE, [](drr_volume &v, double *) { v.mu_water_per_mm = inf_value; }, "inf mu water");
    // Found by fuzzing: a mu of water of 1e151 per mm rendered infinite line integrals.
    refuse(DRR_ERR_RANGE, [](drr_volume &v, double *) { v.mu_water_per_mm = std::nextafter(DRR_MAX_MU_WATER_PER_MM, 2.0); },
           "mu water beyond the limit");
    refuse(DRR_ERR_NOT_FINITE, [](drr_volume &v, double *) { v.air_threshold_hu = inf_value; }, "inf threshold");
    refuse(DRR_ERR_NOT_FINITE, [](drr_volume &v, double *) { v.air_threshold_hu = nan_value; }, "NaN threshold");
    // A direction: the identity all zero, else orthonormal columns (a mirror allowed).
    const auto set_direction = [](drr_volume &v, std::array<double, 9> d) {
        std::copy(d.begin(), d.end(), v.direction);
    };
    refuse(
        DRR_ERR_NOT_FINITE,
        [&](drr_volume &v, double *) {
            set_direction(v, {1, 0, 0, 0, 1, 0, 0, 0, nan_value});
        },
        "NaN direction");
    refuse(
        DRR_ERR_GEOMETRY,
        [&](drr_volume &v, double *) {
            set_direction(v, {1 + 3 * DRR_DIRECTION_TOLERANCE, 0, 0, 0, 1, 0, 0, 0, 1});
        },
        "direction column not unit");
    refuse(
        DRR_ERR_GEOMETRY,
        [&](drr_volume &v, double *) {
            set_direction(v, {1, 1e-3, 0, 0, 1, 0, 0, 0, 1});
        },
        "direction columns not orthogonal");
    refuse(
        DRR_ERR_GEOMETRY,
        [&](drr_volume &v, double *) {
            set_direction(v, {0, 0, 0, 0, 1, 0, 0, 0, 1});
        },
        "direction with a zero column");
    refuse(
        DRR_ERR_ARGUMENT,
        [&](drr_volume &v, double *) {
            // Within the limits along the voxel axes, but its i axis turned onto y reaches beyond.
            v.spacing_mm[0] = 1e4;
            v.origin_mm[1] = 0.99 * DRR_MAX_COORDINATE_MM;
            set_direction(v, {0, 1, 0, 1, 0, 0, 0, 0, 1});
        },
        "turned volume reaching beyond the limit");

    std::vector<float> mu(Scene::n * Scene::n * Scene::n, 0.01f);
    mu[100] = std::numeric_limits<float>::quiet_NaN();
    refuse(DRR_ERR_NOT_FINITE, [&](drr_volume &v, double *) { v.voxel_type = DRR_VOXEL_F32_MU; v.voxels = mu.data(); },
           "NaN voxel");
    mu[100] = std::numeric_limits<float>::infinity();
    refuse(DRR_ERR_NOT_FINITE, [&](drr_volume &v, double *) { v.voxel_type = DRR_VOXEL_F32_MU; v.voxels = mu.data(); },
           "infinite voxel");
    mu[100] = std::nextafter(float(DRR_MAX_MU_PER_MM), 1e9f);
    refuse(DRR_ERR_RANGE, [&](drr_volume &v, double *) { v.voxel_type = DRR_VOXEL_F32_MU; v.voxels = mu.data(); },
           "mu voxel beyond the limit");
    mu[100] = -0.01f;
    refuse(DRR_ERR_ARGUMENT, [&](drr_volume &v, double *) { v.voxel_type = DRR_VOXEL_F32_MU; v.voxels = mu.data(); },
           "negative mu voxel");
    refuse(DRR_ERR_ALIGNMENT,
           [&](drr_volume &v, double *) { v.voxels = reinterpret_cast<const char *>(scene.voxels.data()) + 1; },
           "misaligned int16 voxels");
    CHECK(drr_set_volume(scene.mem.ctx, nullptr, origin_point()) == DRR_ERR_ARGUMENT);
    CHECK(drr_set_volume(scene.mem.ctx, &scene.vol, nullptr) == DRR_ERR_ARGUMENT);
    CHECK(scene.render_ok() == before);
}

TEST_CASE("drr_set_volume refuses a volume too long for the trilinear step: every render stays bounded" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR)) {
    drr_config cfg = make_config(1, 1, 4, 4, DRR_FEATURE_TRILINEAR);
    cfg.trilinear_step_mm = DRR_MIN_SPACING_MM;
    ContextMemory mem(cfg);
    const int16_t voxel = 0;
    drr_volume vol = describe_volume(1, 1.0, DRR_VOXEL_I16_HU, &voxel);
    vol.spacing_mm[0] = 5000.0;  // a 5 m diagonal holds 5e6 steps of 1 um
    CHECK(drr_set_volume(mem.ctx, &vol, origin_point()) == DRR_ERR_ARGUMENT);
    vol.spacing_mm[0] = 4000.0;  // 4e6 steps: within DRR_MAX_TRILINEAR_SAMPLES
    CHECK(drr_set_volume(mem.ctx, &vol, origin_point()) == DRR_OK);
    // Siddon alone has no such bound.
    const drr_config siddon = make_config(1, 1, 4, 4, DRR_FEATURE_SIDDON);
    ContextMemory exact(siddon);
    vol.spacing_mm[0] = 5000.0;
    CHECK(drr_set_volume(exact.ctx, &vol, origin_point()) == DRR_OK);
}

TEST_CASE("drr_set_view refuses degenerate views with their own status" * needs(DRR_FEATURE_SIDDON)) {
    Scene scene;
    auto refuse = [&](drr_status expected, int index, auto change, const char *what) {
        drr_view v = scene.view;
        change(v);
        expect_refused(scene.mem, expected, what, [&] { return drr_set_view(scene.mem.ctx, index, &v); });
    };
    const auto same = [](drr_view &) {};
    refuse(DRR_ERR_ARGUMENT, -1, same, "negative index");
    refuse(DRR_ERR_CAPACITY, 2, same, "index beyond max_views");
    refuse(DRR_ERR_NOT_FINITE, 1, [](drr_view &v) { v.source_mm[2] = nan_value; }, "NaN source");
    refuse(DRR_ERR_NOT_FINITE, 1, [](drr_view &v) { v.detector_u[0] = inf_value; }, "inf axis");
    refuse(DRR_ERR_NOT_FINITE, 1, [](drr_view &v) { v.detector_v[1] = inf_value; }, "inf v axis");
    refuse(DRR_ERR_NOT_FINITE, 1, [](drr_view &v) { v.detector_center_mm[0] = nan_value; }, "NaN detector centre");
    refuse(DRR_ERR_NOT_FINITE, 1, [](drr_view &v) { v.pixel_mm[1] = nan_value; }, "NaN pitch");
    refuse(DRR_ERR_ARGUMENT, 1, [](drr_view &v) { v.pixel_mm[0] = 0.0; }, "zero pitch");
    refuse(DRR_ERR_ARGUMENT, 1, [](drr_view &v) { v.pixel_mm[1] = -1.0; }, "negative pitch");
    refuse(DRR_ERR_ARGUMENT, 1, [](drr_view &v) { v.cols = 0; }, "zero columns");
    refuse(DRR_ERR_ARGUMENT, 1, [](drr_view &v) { v.rows = -2; }, "negative rows");
    refuse(DRR_ERR_CAPACITY, 1, [](drr_view &v) { v.cols = 21; }, "wider than max_cols");
    refuse(DRR_ERR_CAPACITY, 1, [](drr_view &v) { v.rows = 11; }, "taller than max_rows");
    refuse(DRR_ERR_GEOMETRY, 1, [](drr_view &v) { v.detector_u[0] *= 1.01; v.detector_u[2] *= 1.01; }, "non-unit u");
    refuse(DRR_ERR_GEOMETRY, 1, [](drr_view &v) { for (double &x : v.detector_v) x = 0.0; }, "zero-length v");
    refuse(DRR_ERR_GEOMETRY, 1, [](drr_view &v) { for (double &x : v.detector_u) x = 0.0; }, "zero-length u");
    refuse(DRR_ERR_GEOMETRY, 1, [](drr_view &v) { std::memcpy(v.detector_v, v.detector_u, sizeof v.detector_u); },
           "parallel axes");
    refuse(DRR_ERR_GEOMETRY, 1,
           [](drr_view &v) {
               const double c = std::cos(0.01), s = std::sin(0.01);
               const double u0 = v.detector_u[0], u2 = v.detector_u[2];
               v.detector_v[0] = s * u0;
               v.detector_v[1] = -c;
               v.detector_v[2] = s * u2;
           },
           "non-orthogonal axes");
    refuse(DRR_ERR_GEOMETRY, 1,
           [](drr_view &v) {
               for (int a = 0; a < 3; ++a)
                   v.source_mm[a] = v.detector_center_mm[a] + 40.0 * v.detector_u[a] - 7.0 * v.detector_v[a];
           },
           "source on the detector plane");
    refuse(DRR_ERR_ARGUMENT, 1, [](drr_view &v) { v.source_mm[0] = 1.1 * DRR_MAX_COORDINATE_MM; },
           "source beyond the limit");
    refuse(DRR_ERR_ARGUMENT, 1, [](drr_view &v) { v.pixel_mm[0] = DRR_MAX_COORDINATE_MM / 10.0; },
           "detector wider than the limit");
    CHECK(drr_set_view(scene.mem.ctx, 1, nullptr) == DRR_ERR_ARGUMENT);
}

TEST_CASE("drr_view_from_gantry refuses bad numbers and leaves its output alone") {
    drr_view out;
    std::memset(&out, 0x5A, sizeof out);
    drr_view copy = out;
    // Each of its numbers (SAD, SID, gantry angle, pitch) NaN or infinite.
    for (int k = 0; k < 4; ++k)
        for (double bad : {nan_value, inf_value, -inf_value}) {
            CAPTURE(k);
            CAPTURE(bad);
            double x[4] = {1000, 1500, 0, 1};
            x[k] = bad;
            CHECK(drr_view_from_gantry(x[0], x[1], x[2], 8, 8, x[3], &out) == DRR_ERR_NOT_FINITE);
        }
    CHECK(drr_view_from_gantry(0, 1500, 0, 8, 8, 1, &out) == DRR_ERR_ARGUMENT);
    CHECK(drr_view_from_gantry(1000, -5, 0, 8, 8, 1, &out) == DRR_ERR_ARGUMENT);
    CHECK(drr_view_from_gantry(1000, 1500, 0, 0, 8, 1, &out) == DRR_ERR_ARGUMENT);
    CHECK(drr_view_from_gantry(1000, 1500, 0, 8, 8, 0, &out) == DRR_ERR_ARGUMENT);
    CHECK(drr_view_from_gantry(1000, 1500, 0, 8, 8, 1, nullptr) == DRR_ERR_ARGUMENT);
    CHECK(std::memcmp(&out, &copy, sizeof out) == 0);
}

TEST_CASE("drr_render refuses bad calls and leaves the image untouched" * needs(DRR_FEATURE_SIDDON)) {
    Scene scene;
    std::vector<float> image(200, sentinel);
    auto refuse = [&](drr_status expected, int view, int32_t method, const drr_pose *pose, size_t len,
                      const char *what) {
        expect_refused(scene.mem, expected, what,
                       [&] { return drr_render(scene.mem.ctx, view, method, pose, image.data(), len); });
        for (float p : image) REQUIRE(p == sentinel);
    };
    drr_pose nan_pose = scene.pose;
    nan_pose.ry_deg = nan_value;
    drr_pose inf_pose = scene.pose;
    inf_pose.tz_mm = -inf_value;
    refuse(DRR_ERR_NOT_FINITE, 0, DRR_METHOD_SIDDON, &nan_pose, 200, "NaN pose");
    refuse(DRR_ERR_NOT_FINITE, 0, DRR_METHOD_SIDDON, &inf_pose, 200, "infinite pose");
    drr_pose far_pose = scene.pose;
    far_pose.ty_mm = 2.0 * DRR_MAX_COORDINATE_MM;
    refuse(DRR_ERR_ARGUMENT, 0, DRR_METHOD_SIDDON, &far_pose, 200, "translation beyond the limit");
    drr_pose spun = scene.pose;
    spun.rz_deg = std::nextafter(DRR_MAX_ROTATION_DEG, 1e9);  // found by fuzzing: -2.7e214 degrees rendered
    refuse(DRR_ERR_ARGUMENT, 0, DRR_METHOD_SIDDON, &spun, 200, "rotation beyond the limit");
    spun.rz_deg = -DRR_MAX_ROTATION_DEG;
    CHECK(drr_render(scene.mem.ctx, 0, DRR_METHOD_SIDDON, &spun, image.data(), 200) == DRR_OK);
    std::fill(image.begin(), image.end(), sentinel);
    refuse(DRR_ERR_ARGUMENT, 0, DRR_METHOD_SIDDON, nullptr, 200, "NULL pose");
    refuse(DRR_ERR_ARGUMENT, 0, 0, &scene.pose, 200, "unknown method");
    refuse(DRR_ERR_ARGUMENT, 0, 99, &scene.pose, 200, "unknown method");
    refuse(DRR_ERR_UNSUPPORTED, 0, DRR_METHOD_TRILINEAR, &scene.pose, 200, "method not configured");
    refuse(DRR_ERR_MEMORY, 0, DRR_METHOD_SIDDON, &scene.pose, 199, "image too small");
    refuse(DRR_ERR_MEMORY, 0, DRR_METHOD_SIDDON, &scene.pose, 0, "empty image");
    refuse(DRR_ERR_ARGUMENT, -1, DRR_METHOD_SIDDON, &scene.pose, 200, "negative view");
    refuse(DRR_ERR_CAPACITY, 2, DRR_METHOD_SIDDON, &scene.pose, 200, "view beyond max_views");
    refuse(DRR_ERR_STATE, 1, DRR_METHOD_SIDDON, &scene.pose, 200, "view never set");
    CHECK(drr_render(scene.mem.ctx, 0, DRR_METHOD_SIDDON, &scene.pose, nullptr, 200) == DRR_ERR_ARGUMENT);
    CHECK(drr_render(scene.mem.ctx, 0, DRR_METHOD_SIDDON, &scene.pose, image.data(), 200) == DRR_OK);
}

TEST_CASE("Every status has its own name") {
    std::set<std::string> names;
    for (drr_status s = DRR_OK; s >= DRR_ERR_INTERNAL; --s) {
        const std::string name = drr_status_string(s);
        CHECK(name.rfind("DRR_", 0) == 0);
        names.insert(name);
    }
    CHECK(names.size() == size_t(1 - DRR_ERR_INTERNAL));
    CHECK(std::string(drr_status_string(-1000)) == "unknown drr_status");
    CHECK(std::string(drr_status_string(5)) == "unknown drr_status");
}
