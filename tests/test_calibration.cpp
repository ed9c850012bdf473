// SPDX-License-Identifier: Apache-2.0
// A clinic's HU-to-attenuation curve (drr_volume.calibration): each HU gets the mu the curve says
// (linear between points, constant beyond them) in ray casting and in slabs, the same as a float
// CT of those mu, bit for bit for Siddon; held in the context, checked with exact statuses.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "api_support.hpp"
#include "slab_support.hpp"

namespace {

using namespace drr::test;

// A multi-segment curve in the bilinear spirit: air, lung, water, bone, dense bone.
constexpr int all_points = 1 << 30;  // refuse()'s default count: that of the points given

const drr_calibration_point curve[] = {
    {-1000.0, 0.0}, {-700.0, 0.0058}, {0.0, 0.0195}, {1000.0, 0.0305}, {3000.0, 0.058}};
constexpr int curve_points = 5;

// The curve at `hu`, written out for the test: linear between points, constant beyond.
double curve_at(double hu) {
    if (hu <= curve[0].hu) return curve[0].mu_per_mm;
    for (int p = 1; p < curve_points; ++p)
        if (hu <= curve[p].hu) {
            const double t = (hu - curve[p - 1].hu) / (curve[p].hu - curve[p - 1].hu);
            return curve[p - 1].mu_per_mm + t * (curve[p].mu_per_mm - curve[p - 1].mu_per_mm);
        }
    return curve[curve_points - 1].mu_per_mm;
}

drr_config calibrated_config(uint32_t features, int threads = 1, int side = 32) {
    drr_config cfg = make_config(threads, 1, side, side, features);
    cfg.calibration = 1;
    return cfg;
}

drr_volume with_curve(drr_volume v, const drr_calibration_point *points = curve, int count = curve_points) {
    v.calibration = points;
    v.calibration_points = count;
    return v;
}

std::vector<float> render(drr_context *ctx, const drr_volume &volume, int32_t method, double gantry, int side,
                          const drr_pose &pose = {0, 0, 0, 0, 0, 0}) {
    REQUIRE(drr_set_volume(ctx, &volume, origin_point()) == DRR_OK);
    drr_view view;
    REQUIRE(drr_view_from_gantry(500.0, 700.0, gantry, side, side, 1.0, &view) == DRR_OK);
    REQUIRE(drr_set_view(ctx, 0, &view) == DRR_OK);
    std::vector<float> image(std::size_t(side) * side);
    REQUIRE(drr_render(ctx, 0, method, &pose, image.data(), image.size()) == DRR_OK);
    return image;
}

TEST_CASE("Calibration: a block of one HU integrates the curve's mu at that HU, beyond its ends too" *
          needs_a_ray_caster()) {
    // 12^3 voxels of 2 mm, a block of voxels 2..9 (16 mm) in air; the central ray of a gantry-90
    // view crosses the whole block along x.
    const int n = 12, side = 5;
    ContextMemory mem(calibrated_config(ray_cast_features(), 1, side));
    for (double hu : {-1024.0, -1000.0, -850.0, -700.0, -300.0, 0.0, 400.0, 1000.0, 2200.0, 3000.0, 3500.0}) {
        std::vector<int16_t> voxels(std::size_t(n) * n * n, -1000);
        for (int k = 2; k <= 9; ++k)
            for (int j = 2; j <= 9; ++j)
                for (int i = 2; i <= 9; ++i) voxels[(std::size_t(k) * n + j) * n + i] = int16_t(hu);
        const drr_volume volume = with_curve(describe_volume(n, 2.0, DRR_VOXEL_I16_HU, voxels.data()));
        const double expected = 16.0 * double(float(curve_at(hu)));  // the table holds floats
        for (int32_t method : ray_cast_methods()) {
            CAPTURE(hu);
            CAPTURE(method);
            const float centre = render(mem.ctx, volume, method, 90.0, side)[side * side / 2];
            if (method == DRR_METHOD_SIDDON)
                CHECK(double(centre) == doctest::Approx(expected).epsilon(1e-6));
            else  // trilinear: the block's edges ramp over a voxel, the same area as the box
                CHECK(double(centre) == doctest::Approx(expected).epsilon(2e-3));
        }
    }
}

TEST_CASE("Calibration: an int16 CT with a curve renders as the float CT of the curve's mu" * needs_a_ray_caster()) {
    const int n = 24;
    const std::vector<int16_t> hu = textured_phantom(n);
    std::vector<float> mu(hu.size());
    for (std::size_t v = 0; v < hu.size(); ++v) mu[v] = float(curve_at(hu[v]));
    drr_volume calibrated = with_curve(describe_volume(n, 2.0, DRR_VOXEL_I16_HU, hu.data()));
    drr_volume as_mu = describe_volume(n, 2.0, DRR_VOXEL_F32_MU, mu.data());
    // Air is what has no mu at all in both, so that both clip rays to one box.
    calibrated.air_threshold_hu = as_mu.air_threshold_hu = -1000.0;
    const drr_pose pose{3.0, -2.0, 5.0, 2.0, -1.0, 3.0};
    for (int32_t method : ray_cast_methods()) {
        ContextMemory one(calibrated_config(ray_cast_features(), 1, 40));
        ContextMemory three(calibrated_config(ray_cast_features(), 3, 40));
        const std::vector<float> a = render(one.ctx, calibrated, method, 35.0, 40, pose);
        const std::vector<float> b = render(one.ctx, as_mu, method, 35.0, 40, pose);
        const std::vector<float> c = render(three.ctx, calibrated, method, 35.0, 40, pose);
        const float peak = *std::max_element(b.begin(), b.end());
        CHECK(peak > 0.2f);
        CHECK(std::memcmp(a.data(), c.data(), a.size() * sizeof(float)) == 0);  // any thread count
        // The same samples of the same mu, summed alike: the same bits.
        CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
        // Without the curve the same voxels follow the linear formula: another image.
        const std::vector<float> linear =
            render(one.ctx, describe_volume(n, 2.0, DRR_VOXEL_I16_HU, hu.data()), method, 35.0, 40, pose);
        CHECK(std::memcmp(a.data(), linear.data(), a.size() * sizeof(float)) != 0);
    }
}

TEST_CASE("Calibration: the curve is read into the context (not borrowed), and the air threshold reads it" *
          needs(DRR_FEATURE_SIDDON)) {
    const int n = 12, side = 5;
    std::vector<int16_t> voxels(std::size_t(n) * n * n, -1000);
    for (std::size_t v = 0; v < voxels.size(); ++v)
        if (v % 3 == 0) voxels[v] = -800;  // lung-like: above the threshold of -900 in HU
    std::array<drr_calibration_point, 3> points{{{-1000.0, 0.0}, {-800.0, 0.004}, {0.0, 0.02}}};
    ContextMemory mem(calibrated_config(DRR_FEATURE_SIDDON, 1, side));
    const drr_volume volume = with_curve(describe_volume(n, 2.0, DRR_VOXEL_I16_HU, voxels.data()), points.data(), 3);
    const std::vector<float> before = render(mem.ctx, volume, DRR_METHOD_SIDDON, 0.0, side);
    CHECK(before[side * side / 2] > 0.0f);
    points[1].mu_per_mm = 1.0;  // the caller's copy changes; the context's does not
    drr_view view;
    REQUIRE(drr_view_from_gantry(500.0, 700.0, 0.0, side, side, 1.0, &view) == DRR_OK);
    std::vector<float> after(before.size());
    const drr_pose identity{0, 0, 0, 0, 0, 0};
    REQUIRE(drr_render(mem.ctx, 0, DRR_METHOD_SIDDON, &identity, after.data(), after.size()) == DRR_OK);
    CHECK(std::memcmp(before.data(), after.data(), before.size() * sizeof(float)) == 0);
    // A curve that gives -800 HU no more mu than the threshold's makes it air: nothing is left.
    const std::array<drr_calibration_point, 2> flat{{{-1000.0, 0.001}, {-700.0, 0.001}}};
    const std::vector<float> air =
        render(mem.ctx, with_curve(describe_volume(n, 2.0, DRR_VOXEL_I16_HU, voxels.data()), flat.data(), 2),
               DRR_METHOD_SIDDON, 0.0, side);
    CHECK(std::all_of(air.begin(), air.end(), [](float x) { return x == 0.0f; }));
}

TEST_CASE("Calibration: bad curves are refused with their own status and keep the old volume" *
          needs(DRR_FEATURE_SIDDON)) {
    const int n = 8;
    const std::vector<int16_t> voxels = textured_phantom(n);
    const std::vector<float> mu(voxels.size(), 0.01f);
    ContextMemory mem(calibrated_config(DRR_FEATURE_SIDDON, 1, 8));
    const drr_volume good = with_curve(describe_volume(n, 2.0, DRR_VOXEL_I16_HU, voxels.data()));
    REQUIRE(drr_set_volume(mem.ctx, &good, origin_point()) == DRR_OK);
    const auto refuse = [&](drr_status expected, std::vector<drr_calibration_point> points, const char *what,
                            int count = all_points) {
        drr_volume v = good;
        v.calibration = points.empty() ? nullptr : points.data();
        v.calibration_points = count == all_points ? int(points.size()) : count;
        expect_refused(mem, expected, what, [&] { return drr_set_volume(mem.ctx, &v, origin_point()); });
    };
    const double nan = nan_value, inf = inf_value;
    refuse(DRR_ERR_ARGUMENT, {{0, 0.02}}, "one point");
    refuse(DRR_ERR_ARGUMENT, std::vector<drr_calibration_point>(DRR_MAX_CALIBRATION_POINTS + 1, {0, 0.02}),
           "too many points");
    refuse(DRR_ERR_ARGUMENT, {}, "NULL points with a count", 2);
    refuse(DRR_ERR_ARGUMENT, {{-1000, 0}, {0, 0.02}}, "points with a count of 0", 0);
    refuse(DRR_ERR_ARGUMENT, {{-1000, 0}, {0, 0.02}}, "negative count", -2);
    refuse(DRR_ERR_ARGUMENT, {{-1000, 0}, {0, 0.02}, {0, 0.03}}, "HU repeated");
    refuse(DRR_ERR_ARGUMENT, {{-1000, 0}, {500, 0.02}, {100, 0.03}}, "HU decreasing");
    refuse(DRR_ERR_NOT_FINITE, {{-1000, 0}, {nan, 0.02}}, "NaN HU");
    refuse(DRR_ERR_NOT_FINITE, {{-1000, 0}, {0, inf}}, "infinite mu");
    refuse(DRR_ERR_ARGUMENT, {{-1000, -0.001}, {0, 0.02}}, "negative mu");
    refuse(DRR_ERR_ARGUMENT, {{-1000, 0}, {0, 0.02}, {1000, 0.019}}, "mu falling as HU rise");
    refuse(DRR_ERR_RANGE, {{-1000, 0}, {0, std::nextafter(DRR_MAX_MU_PER_MM, 1e9)}}, "mu beyond the limit");
    {
        drr_volume v = good;
        v.voxel_type = DRR_VOXEL_F32_MU;
        v.voxels = mu.data();
        expect_refused(mem, DRR_ERR_ARGUMENT, "curve with float mu voxels",
                       [&] { return drr_set_volume(mem.ctx, &v, origin_point()); });
        v = good;
        v.mu_water_per_mm = 0.02;
        expect_refused(mem, DRR_ERR_ARGUMENT, "curve with a mu of water",
                       [&] { return drr_set_volume(mem.ctx, &v, origin_point()); });
    }
    // A context configured without calibration has no room for a curve.
    ContextMemory plain(make_config(1, 1, 8, 8, DRR_FEATURE_SIDDON));
    expect_refused(plain, DRR_ERR_UNSUPPORTED, "curve without calibration",
                   [&] { return drr_set_volume(plain.ctx, &good, origin_point()); });
    drr_config bad = calibrated_config(DRR_FEATURE_SIDDON);
    bad.calibration = 2;
    CHECK(drr_context_size(&bad) == 0);
}

TEST_CASE("Calibration: the context holds the table only when configured for it" * needs(DRR_FEATURE_SIDDON)) {
    const drr_config plain = make_config(1, 1, 8, 8, DRR_FEATURE_SIDDON);
    const drr_config calibrated = calibrated_config(DRR_FEATURE_SIDDON, 1, 8);
    // 65536 floats, a multiple of the context alignment.
    CHECK(drr_context_size(&calibrated) - drr_context_size(&plain) == 65536 * 4);
}

TEST_CASE("Calibration: slabs are built through the curve and know it by the fingerprint" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    using namespace drr::test::lightfield;
    const std::vector<int16_t> voxels = textured_phantom(phantom_n);
    const drr_volume linear = describe_volume(phantom_n, spacing_mm, DRR_VOXEL_I16_HU, voxels.data());
    const drr_volume calibrated = with_curve(linear);
    const std::array<drr_calibration_point, 2> other_points{{{-1000.0, 0.0}, {1000.0, 0.04}}};
    const drr_volume other = with_curve(linear, other_points.data(), 2);
    drr_config cfg = config_of(Setup{});
    cfg.calibration = 1;
    ContextMemory mem(cfg);
    drr_view view;
    REQUIRE(drr_view_from_gantry(sad_mm, sid_mm, 0.0, detector_cols, detector_rows, pitch_mm, &view) == DRR_OK);
    std::uint64_t fingerprint[3];
    const drr_volume *volumes[3] = {&linear, &calibrated, &other};
    for (int v = 0; v < 3; ++v) {
        REQUIRE(drr_set_volume(mem.ctx, volumes[v], origin_point()) == DRR_OK);
        REQUIRE(drr_ct_fingerprint(mem.ctx, &fingerprint[v]) == DRR_OK);
    }
    CHECK(fingerprint[0] != fingerprint[1]);
    CHECK(fingerprint[1] != fingerprint[2]);
    REQUIRE(drr_set_volume(mem.ctx, &calibrated, origin_point()) == DRR_OK);
    REQUIRE(drr_set_view(mem.ctx, 0, &view) == DRR_OK);
    drr_slab_info info;
    REQUIRE(drr_slab_plan(mem.ctx, 0, &search_space, focal_mm, image_mm, DRR_SLAB_F32, &info) == DRR_OK);
    const std::vector<float> samples = render_slices(mem.ctx, info);
    const Slab slab = make_slab(info, samples.data(), samples.size() * sizeof(float));
    REQUIRE(drr_attach_slab(mem.ctx, 0, slab.blob.data(), slab.blob.size()) == DRR_OK);
    // At the identity pose every pixel's ray is a slab sample: the light field gives Siddon's image.
    const std::size_t pixels = std::size_t(view.cols) * std::size_t(view.rows);
    std::vector<float> lf(pixels), exact(pixels);
    REQUIRE(drr_render(mem.ctx, 0, DRR_METHOD_LIGHTFIELD, &identity, lf.data(), pixels) == DRR_OK);
    REQUIRE(drr_render(mem.ctx, 0, DRR_METHOD_SIDDON, &identity, exact.data(), pixels) == DRR_OK);
    const float peak = *std::max_element(exact.begin(), exact.end());
    CHECK(peak > 0.5f);
    for (std::size_t p = 0; p < pixels; ++p) REQUIRE(std::abs(lf[p] - exact[p]) <= 1e-4f * peak);
    // The slab belongs to the calibrated CT: with the linear formula it is refused.
    REQUIRE(drr_set_volume(mem.ctx, &linear, origin_point()) == DRR_OK);
    REQUIRE(drr_set_view(mem.ctx, 0, &view) == DRR_OK);
    CHECK(drr_attach_slab(mem.ctx, 0, slab.blob.data(), slab.blob.size()) == DRR_ERR_MISMATCH);
}

}  // namespace

namespace {

TEST_CASE("drr_calibrated_mu: the curve's value at any HU, and the curve's status when it is bad") {
    for (double hu : {-5000.0, -1000.0, -999.5, -700.0, -123.25, 0.0, 999.0, 2500.0, 3000.0, 1e9}) {
        double mu = -1.0;
        REQUIRE(drr_calibrated_mu(curve, curve_points, hu, &mu) == DRR_OK);
        CHECK(mu == doctest::Approx(curve_at(hu)).epsilon(1e-15));
    }
    double mu = -1.0;
    CHECK(drr_calibrated_mu(curve, curve_points, -inf_value, &mu) == DRR_OK);
    CHECK(mu == 0.0);
    mu = -1.0;
    CHECK(drr_calibrated_mu(curve, curve_points, nan_value, &mu) == DRR_ERR_NOT_FINITE);
    CHECK(drr_calibrated_mu(curve, 1, 0.0, &mu) == DRR_ERR_ARGUMENT);
    CHECK(drr_calibrated_mu(nullptr, 2, 0.0, &mu) == DRR_ERR_ARGUMENT);
    CHECK(drr_calibrated_mu(curve, curve_points, 0.0, nullptr) == DRR_ERR_ARGUMENT);
    const drr_calibration_point backwards[2] = {{100.0, 0.01}, {-100.0, 0.02}};
    CHECK(drr_calibrated_mu(backwards, 2, 0.0, &mu) == DRR_ERR_ARGUMENT);
    CHECK(mu == -1.0);  // untouched on failure
}

}  // namespace
