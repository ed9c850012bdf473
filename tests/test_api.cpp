// SPDX-License-Identifier: Apache-2.0
// The C API end to end: life cycle, determinism across thread counts, sizes.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "api_support.hpp"

using namespace drr::test;

namespace {

std::vector<float> render_with_threads(int threads, const std::vector<int16_t> &voxels, int n, int32_t method,
                                       double gantry, const drr_pose &pose) {
    const drr_config cfg = make_config(threads, 2, 61, 47, ray_cast_features());
    ContextMemory mem(cfg);
    const drr_volume vol = describe_volume(n, 3.0, DRR_VOXEL_I16_HU, voxels.data());
    const double iso[3] = {2.0, -1.0, 3.0};
    REQUIRE(drr_set_volume(mem.ctx, &vol, iso) == DRR_OK);
    drr_view view;
    REQUIRE(drr_view_from_gantry(600.0, 900.0, gantry, 61, 47, 3.1, &view) == DRR_OK);
    REQUIRE(drr_set_view(mem.ctx, 1, &view) == DRR_OK);
    std::vector<float> image(61 * 47, -1.0f);
    REQUIRE(drr_render(mem.ctx, 1, method, &pose, image.data(), image.size()) == DRR_OK);
    return image;
}

}  // namespace

TEST_CASE("Images are bitwise identical for 1 to 16 threads, each ray caster" * needs_a_ray_caster()) {
    const int n = 48;
    const auto voxels = textured_phantom(n);
    const drr_pose pose = {4.0, -3.0, 10.0, 5.0, -2.0, 7.0};
    for (int32_t method : ray_cast_methods()) {
        for (double gantry : {0.0, 37.0, 90.0}) {
            const std::vector<float> one = render_with_threads(1, voxels, n, method, gantry, pose);
            double total = 0;
            for (float v : one) total += v;
            CHECK(total > 10.0);
            for (int threads : {2, 3, 4, 7, 16}) {
                const std::vector<float> many = render_with_threads(threads, voxels, n, method, gantry, pose);
                CHECK_MESSAGE(std::memcmp(one.data(), many.data(), one.size() * sizeof(float)) == 0,
                              "method ", method, " gantry ", gantry, " threads ", threads);
            }
        }
    }
}

TEST_CASE("Context size grows with what the configuration holds, and init refuses less" * needs(DRR_FEATURE_SIDDON)) {
    const drr_config one_view = make_config(2, 1, 512, 512, DRR_FEATURE_SIDDON);
    const drr_config eight_views = make_config(2, 8, 512, 512, DRR_FEATURE_SIDDON);
    const size_t small = drr_context_size(&one_view);
    const size_t large = drr_context_size(&eight_views);
    CHECK(small > 0);
    CHECK(large > small);
    CHECK(small % DRR_CONTEXT_ALIGNMENT == 0);
    CHECK(large % DRR_CONTEXT_ALIGNMENT == 0);

    void *memory = std::aligned_alloc(64, large);
    drr_context *ctx = nullptr;
    CHECK(drr_context_init(memory, large - 1, &eight_views, &ctx) == DRR_ERR_MEMORY);
    CHECK(ctx == nullptr);
    CHECK(drr_context_init(memory, large, &eight_views, &ctx) == DRR_OK);
    CHECK(ctx != nullptr);
    std::free(memory);
}

TEST_CASE("drr_context_size holds what the scene needs and no more" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD | DRR_FEATURE_REGISTRATION)) {
    const auto size = [](uint32_t features, int views, int threads = 2, int bins = 0, uint64_t slab_buffer = 0) {
        drr_config cfg = make_config(threads, views, 512, 512, features);
        cfg.histogram_bins = bins;
        cfg.slab_buffer_bytes = slab_buffer;
        const size_t bytes = drr_context_size(&cfg);
        REQUIRE(bytes > 0);
        return bytes;
    };
    const size_t plane = 512 * 512 * sizeof(float);
    const uint32_t ray_cast = DRR_FEATURE_SIDDON, reg = DRR_FEATURE_REGISTRATION, lf = DRR_FEATURE_LIGHTFIELD;
    // Ray casting alone: the state and the views, no image plane.
    const size_t one_view = size(ray_cast, 1), two_views = size(ray_cast, 2);
    CHECK(one_view < 16384);
    CHECK(two_views - one_view < 1024);
    if (compiled(DRR_FEATURE_TRILINEAR)) CHECK(size(ray_cast | DRR_FEATURE_TRILINEAR, 1) == one_view);
    // Registration: per view a DRR, two derivative planes and the binned levels, just over 4 planes.
    const size_t registration_one = size(ray_cast | reg, 1) - one_view;
    const size_t registration_two = size(ray_cast | reg, 2) - two_views;
    CHECK(registration_one > 4 * plane);
    CHECK(registration_one < 5 * plane);
    CHECK(registration_two > 2 * registration_one - 16384);
    CHECK(registration_two < 2 * registration_one);
    // Mutual information: a joint histogram per thread, bins^2 counts each.
    const size_t histograms_2 = size(ray_cast | reg, 1, 2, 32) - size(ray_cast | reg, 1, 2);
    const size_t histograms_4 = size(ray_cast | reg, 1, 4, 32) - size(ray_cast | reg, 1, 4);
    CHECK(histograms_2 >= 2 * 32 * 32 * sizeof(uint32_t));
    CHECK(histograms_4 >= 2 * histograms_2 - 128);
    CHECK(histograms_4 <= 2 * histograms_2 + 128);
    // Light fields: borrowed slabs cost a slot per view; loaded ones their buffers, 64-byte aligned.
    const size_t borrowed = size(lf, 2);
    CHECK(borrowed - two_views < 2 * 1024);
    const uint64_t slab = 225u * 1024 * 1024 + 17;
    CHECK(size(lf, 2, 2, 0, slab) - borrowed == 2 * ((slab + 63) / 64 * 64));
    CHECK(size(lf | reg, 2) - borrowed == registration_two);
}

TEST_CASE("A copied context renders the same image" * needs(DRR_FEATURE_SIDDON)) {
    const int n = 32;
    const auto voxels = textured_phantom(n);
    const drr_config cfg = make_config(2, 1, 40, 30, DRR_FEATURE_SIDDON);
    ContextMemory original(cfg);
    const drr_volume vol = describe_volume(n, 4.0, DRR_VOXEL_I16_HU, voxels.data());
    REQUIRE(drr_set_volume(original.ctx, &vol, origin_point()) == DRR_OK);
    drr_view view;
    REQUIRE(drr_view_from_gantry(700.0, 1000.0, 30.0, 40, 30, 4.0, &view) == DRR_OK);
    REQUIRE(drr_set_view(original.ctx, 0, &view) == DRR_OK);

    void *copy = std::aligned_alloc(64, original.size);
    std::memcpy(copy, original.bytes, original.size);
    const drr_pose pose = {1, 2, 3, 4, 5, 6};
    std::vector<float> a(40 * 30), b(40 * 30);
    REQUIRE(drr_render(original.ctx, 0, DRR_METHOD_SIDDON, &pose, a.data(), a.size()) == DRR_OK);
    std::memset(original.bytes, 0, original.size);  // the copy must not lean on the original
    REQUIRE(drr_render(static_cast<drr_context *>(copy), 0, DRR_METHOD_SIDDON, &pose, b.data(), b.size()) ==
            DRR_OK);
    CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
    std::free(copy);
}

TEST_CASE("Version macros and the runtime version agree") {
    CHECK(drr_version_number() == DRR_VERSION_NUMBER);
    CHECK(DRR_VERSION_NUMBER == DRR_VERSION_MAJOR * 10000 + DRR_VERSION_MINOR * 100 + DRR_VERSION_PATCH);
}

TEST_CASE("The gantry shorthand follows the convention of DESIGN.md") {
    drr_view v;
    REQUIRE(drr_view_from_gantry(1000.0, 1500.0, 90.0, 4, 3, 0.5, &v) == DRR_OK);
    CHECK(v.source_mm[0] == doctest::Approx(1000.0));
    CHECK(std::abs(v.source_mm[2]) < 1e-9);
    CHECK(v.detector_center_mm[0] == doctest::Approx(-500.0));
    CHECK(std::abs(v.detector_u[0]) < 1e-12);
    CHECK(v.detector_u[2] == doctest::Approx(-1.0));
    CHECK(v.detector_v[1] == -1.0);
    CHECK(v.cols == 4);
    CHECK(v.rows == 3);
    CHECK(v.pixel_mm[0] == 0.5);
    CHECK(v.pixel_mm[1] == 0.5);
}

TEST_CASE("Rendering through drr.h matches the closed form of a water box, each ray caster" * needs_a_ray_caster()) {
    // 20 x 20 x 20 voxels of 2 mm, water box of voxels 5..14 on every axis: 20 mm thick.
    const int n = 20;
    std::vector<int16_t> voxels(n * n * n, -1000);
    for (int k = 5; k < 15; ++k)
        for (int j = 5; j < 15; ++j)
            for (int i = 5; i < 15; ++i) voxels[(k * n + j) * n + i] = 0;
    const drr_config cfg = make_config(1, 1, 3, 3, ray_cast_features());
    ContextMemory mem(cfg);
    const drr_volume vol = describe_volume(n, 2.0, DRR_VOXEL_I16_HU, voxels.data());
    REQUIRE(drr_set_volume(mem.ctx, &vol, origin_point()) == DRR_OK);
    drr_view view;
    REQUIRE(drr_view_from_gantry(1000.0, 1500.0, 0.0, 3, 3, 0.3, &view) == DRR_OK);
    REQUIRE(drr_set_view(mem.ctx, 0, &view) == DRR_OK);
    const drr_pose identity = {0, 0, 0, 0, 0, 0};
    // Moving the CT 30 mm along x takes the box (x within +-10 mm) off the central ray, which runs along z.
    const drr_pose shifted = {0, 0, 0, 30.0, 0, 0};
    for (int32_t method : ray_cast_methods()) {
        CAPTURE(method);
        std::vector<float> image(9);
        REQUIRE(drr_render(mem.ctx, 0, method, &identity, image.data(), image.size()) == DRR_OK);
        // The trilinear field ramps over one voxel at each face: the central ray still integrates 20 mm of water.
        CHECK(image[4] == doctest::Approx(0.02 * 20.0).epsilon(method == DRR_METHOD_SIDDON ? 1e-6 : 1e-3));
        REQUIRE(drr_render(mem.ctx, 0, method, &shifted, image.data(), image.size()) == DRR_OK);
        CHECK(image[4] == 0.0f);
    }
}
