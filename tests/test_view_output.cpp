// SPDX-License-Identifier: Apache-2.0
// What a view's pixels hold (drr_view_output): a beam-hardening mapping of the line integral,
// polynomial or table, and the intensity scale * exp(-value), applied after ray casting and after
// light-field interpolation exactly as the closed form says; slabs stay line integrals.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "api_support.hpp"
#include "slab_support.hpp"

namespace {

using namespace drr::test;

drr_view_output none() {
    drr_view_output o;
    std::memset(&o, 0, sizeof o);
    o.struct_size = sizeof o;
    return o;
}

drr_view_output polynomial(std::vector<double> c, double intensity_scale = -1.0) {
    drr_view_output o = none();
    o.mapping = DRR_MAPPING_POLYNOMIAL;
    o.count = int32_t(c.size());
    std::copy(c.begin(), c.end(), o.coefficients);
    if (intensity_scale >= 0.0) o.intensity = 1, o.intensity_scale = intensity_scale;
    return o;
}

drr_view_output table(std::vector<double> p, std::vector<double> value) {
    drr_view_output o = none();
    o.mapping = DRR_MAPPING_TABLE;
    o.count = int32_t(p.size());
    std::copy(p.begin(), p.end(), o.table_p);
    std::copy(value.begin(), value.end(), o.table_value);
    return o;
}

// `o` with one field changed (a bad value to refuse).
template <typename Change>
drr_view_output changed(drr_view_output o, Change change) {
    change(o);
    return o;
}

// What the test expects of a pixel of line integral p, written out from drr.h's words.
double expected_pixel(const drr_view_output &o, double p) {
    double v = p;
    if (o.mapping == DRR_MAPPING_POLYNOMIAL) {
        v = 0.0;
        for (int k = 0; k < o.count; ++k) v += o.coefficients[k] * std::pow(p, k + 1);
    } else if (o.mapping == DRR_MAPPING_TABLE) {
        int k = 1;
        while (k < o.count - 1 && p > o.table_p[k]) ++k;
        v = o.table_value[k - 1] +
            (p - o.table_p[k - 1]) / (o.table_p[k] - o.table_p[k - 1]) * (o.table_value[k] - o.table_value[k - 1]);
    }
    if (o.intensity) v = (o.intensity_scale > 0 ? o.intensity_scale : 1.0) * std::exp(-std::max(v, 0.0));
    return v;
}

// A textured phantom in one view; renders with and without an output.
struct Scene {
    static constexpr int n = 24, side = 32;
    std::vector<int16_t> voxels = textured_phantom(n);
    drr_volume volume = describe_volume(n, 2.0, DRR_VOXEL_I16_HU, voxels.data());
    ContextMemory mem;
    drr_view view{};
    explicit Scene(int threads = 1) : mem(make_config(threads, 2, side, side, ray_cast_features())) {
        REQUIRE(drr_set_volume(mem.ctx, &volume, origin_point()) == DRR_OK);
        REQUIRE(drr_view_from_gantry(400.0, 600.0, 25.0, side, side, 2.0, &view) == DRR_OK);
        REQUIRE(drr_set_view(mem.ctx, 0, &view) == DRR_OK);
        REQUIRE(drr_set_view(mem.ctx, 1, &view) == DRR_OK);
    }
    std::vector<float> render(int32_t method, int index = 0) {
        const drr_pose pose{2.0, -1.0, 3.0, 1.0, 2.0, -1.0};
        std::vector<float> image(side * side);
        REQUIRE(drr_render(mem.ctx, index, method, &pose, image.data(), image.size()) == DRR_OK);
        return image;
    }
};

TEST_CASE("View output: polynomial and table mappings and intensities are the closed form of each line integral" *
          needs_a_ray_caster()) {
    const drr_view_output outputs[] = {
        polynomial({0.97, -0.021, 0.0008}),                      // the usual beam-hardening shape: thick rays less
        polynomial({1.0}),                                       // the identity, written as a polynomial
        table({0.0, 0.25, 0.5, 0.7}, {0.0, 0.245, 0.48, 0.66}),  // a step wedge's, continued beyond 0.7
        polynomial({0.97, -0.021}, 0.0),                         // intensity, scale 0 = 1
        polynomial({1.0}, 16383.0),                              // a detector's counts
        polynomial({-1.0, 0.5}, 100.0),                          // mostly below 0: never brighter than the scale
    };
    for (int32_t method : ray_cast_methods()) {
        Scene scene;
        const std::vector<float> p = scene.render(method);
        const float peak = *std::max_element(p.begin(), p.end());
        CHECK(peak > 0.8f);  // rays beyond the table's last point too
        for (const drr_view_output &o : outputs) {
            REQUIRE(drr_set_view_output(scene.mem.ctx, 0, &o) == DRR_OK);
            const std::vector<float> mapped = scene.render(method);
            const std::vector<float> other_view = scene.render(method, 1);
            CHECK(std::memcmp(other_view.data(), p.data(), p.size() * sizeof(float)) == 0);  // per view
            for (std::size_t k = 0; k < p.size(); ++k) {
                const double expected = expected_pixel(o, double(p[k]));
                REQUIRE_MESSAGE(std::abs(double(mapped[k]) - expected) <= 1e-6 * (1.0 + std::abs(expected)), "pixel ",
                                k, ": line integral ", p[k], " gave ", mapped[k], ", expected ", expected);
            }
        }
        const drr_view_output identity = none();
        REQUIRE(drr_set_view_output(scene.mem.ctx, 0, &identity) == DRR_OK);
        const std::vector<float> back = scene.render(method);
        CHECK(std::memcmp(back.data(), p.data(), p.size() * sizeof(float)) == 0);
    }
}

TEST_CASE("View output: the same bits for 1 and 3 threads" * needs_a_ray_caster()) {
    const drr_view_output o = polynomial({0.97, -0.021, 0.0008}, 1000.0);
    for (int32_t method : ray_cast_methods()) {
        Scene one(1), three(3);
        REQUIRE(drr_set_view_output(one.mem.ctx, 0, &o) == DRR_OK);
        REQUIRE(drr_set_view_output(three.mem.ctx, 0, &o) == DRR_OK);
        const std::vector<float> a = one.render(method), b = three.render(method);
        CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
    }
}

TEST_CASE("View output: bad outputs are refused with their own status and change nothing" * needs_a_ray_caster()) {
    Scene scene;
    const auto refuse = [&](drr_status expected, drr_view_output o, const char *what, int index = 0) {
        expect_refused(scene.mem, expected, what, [&] { return drr_set_view_output(scene.mem.ctx, index, &o); });
    };
    refuse(DRR_ERR_ARGUMENT, changed(polynomial({1.0}), [](drr_view_output &o) { o.mapping = 3; }), "unknown mapping");
    refuse(DRR_ERR_ARGUMENT, polynomial({}), "polynomial without terms");
    refuse(DRR_ERR_ARGUMENT, changed(polynomial({1.0}), [](drr_view_output &o) { o.count = DRR_MAX_OUTPUT_TERMS + 1; }),
           "too many terms");
    refuse(DRR_ERR_ARGUMENT, changed(polynomial({1.0}), [](drr_view_output &o) { o.mapping = DRR_MAPPING_NONE; }),
           "a count without a mapping");
    refuse(DRR_ERR_NOT_FINITE, polynomial({1.0, nan_value}), "NaN coefficient");
    refuse(DRR_ERR_ARGUMENT, polynomial({1.0, 2e6}), "coefficient beyond 1e6");
    refuse(DRR_ERR_ARGUMENT, table({0.0}, {0.0}), "table of one point");
    refuse(DRR_ERR_ARGUMENT, table({0.0, 2.0, 1.0}, {0.0, 1.0, 2.0}), "table not increasing");
    // Found by review: points 1e-310 apart made the slope infinite and every pixel NaN.
    refuse(DRR_ERR_ARGUMENT, table({0.0, 1e-310}, {0.0, 0.0}), "table points closer than 1e-6");
    refuse(DRR_ERR_ARGUMENT, changed(polynomial({1.0}), [](drr_view_output &o) { o.struct_size = 8; }),
           "another struct size");
    refuse(DRR_ERR_ARGUMENT, polynomial({1.0}, 2e9), "scale beyond 1e9");
    refuse(DRR_ERR_ARGUMENT, table({-1.0, 2.0}, {0.0, 1.0}), "table below 0");
    refuse(DRR_ERR_NOT_FINITE, table({0.0, inf_value}, {0.0, 1.0}), "infinite table point");
    refuse(DRR_ERR_ARGUMENT, table({0.0, 1.0}, {0.0, 2e9}), "table value beyond the limit");
    refuse(DRR_ERR_ARGUMENT, changed(polynomial({1.0}), [](drr_view_output &o) { o.intensity = 2; }),
           "unknown intensity flag");
    refuse(DRR_ERR_ARGUMENT, changed(polynomial({1.0}, 1.0), [](drr_view_output &o) { o.intensity_scale = -5.0; }),
           "negative scale");
    refuse(DRR_ERR_ARGUMENT, changed(polynomial({1.0}), [](drr_view_output &o) { o.intensity_scale = 3.0; }),
           "scale without intensity");
    refuse(DRR_ERR_NOT_FINITE,
           changed(polynomial({1.0}, 1.0), [](drr_view_output &o) { o.intensity_scale = nan_value; }), "NaN scale");
    refuse(DRR_ERR_CAPACITY, polynomial({1.0}), "view beyond max_views", 2);
    refuse(DRR_ERR_ARGUMENT, polynomial({1.0}), "negative view", -1);
    CHECK(drr_set_view_output(scene.mem.ctx, 0, nullptr) == DRR_ERR_ARGUMENT);
    CHECK(drr_set_view_output(nullptr, 0, nullptr) == DRR_ERR_STATE);
}

TEST_CASE("View output: applied after light-field interpolation; slab samples stay line integrals" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    using namespace drr::test::lightfield;
    lightfield::Scene scene;
    const Slab plain = build_slab(scene);
    const drr_view_output o = polynomial({0.97, -0.021, 0.0008}, 100.0);
    REQUIRE(drr_set_view_output(scene.ctx(), 0, &o) == DRR_OK);
    const Slab with_output = build_slab(scene);
    CHECK(plain.blob.size() == with_output.blob.size());
    CHECK(std::memcmp(plain.blob.data(), with_output.blob.data(), plain.blob.size()) == 0);
    REQUIRE(drr_attach_slab(scene.ctx(), 0, plain.blob.data(), plain.blob.size()) == DRR_OK);
    const std::vector<float> mapped = scene.render(DRR_METHOD_LIGHTFIELD, inside_poses[0]);
    const drr_view_output identity = none();
    REQUIRE(drr_set_view_output(scene.ctx(), 0, &identity) == DRR_OK);
    const std::vector<float> p = scene.render(DRR_METHOD_LIGHTFIELD, inside_poses[0]);
    CHECK(*std::max_element(p.begin(), p.end()) > 0.5f);
    for (std::size_t k = 0; k < p.size(); ++k)
        REQUIRE(std::abs(double(mapped[k]) - expected_pixel(o, double(p[k]))) <= 1e-6 * 100.0);
}

}  // namespace
