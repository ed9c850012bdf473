// SPDX-License-Identifier: Apache-2.0
// Exact ray casting against closed-form line integrals of box phantoms.
#include <doctest/doctest.h>

#include <cstring>
#include <random>

#include "drr/common/context.hpp"
#include "drr/common/geometry.hpp"
#include "drr/common/render.hpp"
#include "drr/siddon/siddon.hpp"
#include "drr/trilinear/trilinear.hpp"
#include "test_support.hpp"

using namespace drr;
using namespace drr::test;

TEST_CASE("Siddon: rays through a voxel-aligned box give mu times the chord length") {
    const std::array<int, 3> dims{23, 17, 29};
    const std::array<double, 3> spacing{1.5, 2.25, 0.8};  // anisotropic
    const std::array<double, 3> origin{-16.0, -18.0, -11.0};
    const std::array<int, 3> lo{4, 3, 6}, hi{17, 12, 21};
    const float mu = 0.0173f;
    const auto voxels = box_voxels<float>(dims, lo, hi, mu, 0.0f);
    const VoxelGrid g = grid_of(describe(dims, spacing, origin, VoxelType::f32_mu, voxels.data()));
    double blo[3], bhi[3];
    box_extent(g, lo, hi, blo, bhi);

    std::mt19937 rng(12345);
    std::uniform_real_distribution<double> far(-120.0, 120.0), near(-14.0, 14.0);
    int hits = 0;
    for (int n = 0; n < 4000; ++n) {
        // Source far outside, target near the box centre or beyond it.
        const double p0[3] = {far(rng), far(rng), far(rng)};
        const double through[3] = {near(rng), near(rng), near(rng)};
        const double p1[3] = {p0[0] + 2.0 * (through[0] - p0[0]), p0[1] + 2.0 * (through[1] - p0[1]),
                              p0[2] + 2.0 * (through[2] - p0[2])};
        const double expected = double(mu) * chord_length(p0, p1, blo, bhi);
        const double got = siddon_line_integral(g, g.whole(), p0, p1);
        // Crossings are placed to 1e-9 of the ray's length (fixed point, 2^-44 per step).
        const double ray = std::sqrt((p1[0] - p0[0]) * (p1[0] - p0[0]) + (p1[1] - p0[1]) * (p1[1] - p0[1]) +
                                     (p1[2] - p0[2]) * (p1[2] - p0[2]));
        REQUIRE(std::abs(got - expected) <= 1e-9 * double(mu) * ray);
        if (expected > 0) ++hits;
    }
    CHECK(hits > 2000);
}

TEST_CASE("Siddon: int16 HU voxels convert with mu_water * (1 + HU/1000), clamped at zero") {
    const std::array<int, 3> dims{10, 10, 10};
    const std::array<int, 3> lo{2, 2, 2}, hi{7, 7, 7};
    const auto voxels = box_voxels<std::int16_t>(dims, lo, hi, 500, -1024);  // air below -1000: mu 0
    VolumeDesc d = describe(dims, {1, 1, 1}, {0, 0, 0}, VoxelType::i16_hu, voxels.data());
    d.mu_water_per_mm = 0.03;
    const VoxelGrid g = grid_of(d);
    const double p0[3] = {-50.0, 4.3, 5.1}, p1[3] = {50.0, 4.3, 5.1};  // along x through 6 voxels
    CHECK(siddon_line_integral(g, g.whole(), p0, p1) == doctest::Approx(0.03 * 1.5 * 6.0).epsilon(1e-12));
}

TEST_CASE("Siddon: a path of more than 1000 voxels matches the closed form to 1e-5") {
    const std::array<int, 3> dims{1500, 3, 3};
    const auto voxels = box_voxels<float>(dims, {0, 0, 0}, {1499, 2, 2}, 0.0193f, 0.0f);
    const VoxelGrid g = grid_of(describe(dims, {0.7, 1.0, 1.0}, {0, 0, 0}, VoxelType::f32_mu, voxels.data()));
    double blo[3], bhi[3];
    box_extent(g, {0, 0, 0}, {1499, 2, 2}, blo, bhi);
    // Slightly oblique, so that it crosses y and z planes too.
    const double p0[3] = {-100.0, 0.2, -0.3}, p1[3] = {1200.0, 1.9, 2.2};
    const double expected = double(0.0193f) * chord_length(p0, p1, blo, bhi);
    const float got = float(siddon_line_integral(g, g.whole(), p0, p1));
    CHECK(expected > 1049 * 0.7 * 0.0193);
    CHECK(std::abs(double(got) - expected) / expected < 1e-5);
}

TEST_CASE("Siddon: rays that miss the box give exactly zero") {
    const std::array<int, 3> dims{8, 8, 8};
    const auto voxels = box_voxels<float>(dims, {0, 0, 0}, {7, 7, 7}, 1.0f, 1.0f);
    const VoxelGrid g = grid_of(describe(dims, {1, 1, 1}, {0, 0, 0}, VoxelType::f32_mu, voxels.data()));
    const double a[3] = {-10, 20, 3}, b[3] = {10, 20, 3};  // passes above
    CHECK(siddon_line_integral(g, g.whole(), a, b) == 0.0);
    const double c[3] = {-10, 3, 3}, e[3] = {-5, 3, 3};  // stops before the box
    CHECK(siddon_line_integral(g, g.whole(), c, e) == 0.0);
    CHECK(trilinear_line_integral(g, g.whole(), 1.0, a, b) == 0.0);
    CHECK(trilinear_line_integral(g, g.whole(), 1.0, c, e) == 0.0);
}

TEST_CASE("Siddon: a segment that starts and ends inside the volume integrates only its own length") {
    const std::array<int, 3> dims{20, 20, 20};
    const auto voxels = box_voxels<float>(dims, {0, 0, 0}, {19, 19, 19}, 0.5f, 0.5f);
    const VoxelGrid g = grid_of(describe(dims, {1, 1, 1}, {0, 0, 0}, VoxelType::f32_mu, voxels.data()));
    const double p0[3] = {3.2, 4.1, 5.7}, p1[3] = {15.9, 12.3, 6.6};
    const double length = std::sqrt(12.7 * 12.7 + 8.2 * 8.2 + 0.9 * 0.9);
    CHECK(siddon_line_integral(g, g.whole(), p0, p1) == doctest::Approx(0.5 * length).epsilon(1e-12));
}

TEST_CASE("Clipping to the tissue box changes no bit where the left-out voxels are zero") {
    const std::array<int, 3> dims{40, 36, 30};
    const std::array<int, 3> lo{9, 5, 7}, hi{30, 28, 20};
    // Texture inside the box, exact zeros around it.
    std::vector<float> voxels(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2], 0.0f);
    for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
            for (int i = lo[0]; i <= hi[0]; ++i)
                voxels[(std::size_t(k) * dims[1] + j) * dims[0] + i] = 0.01f + 0.001f * float((i * 7 + j * 3 + k) % 11);
    const VoxelGrid g = grid_of(describe(dims, {1.2, 1.0, 1.7}, {-24, -18, -25}, VoxelType::f32_mu, voxels.data()));
    IndexBox tissue;
    REQUIRE(scan_voxels(g, -1000.0, 0.02, &tissue) == Status::ok);
    CHECK(tissue.lo[0] == lo[0]);
    CHECK(tissue.hi[2] == hi[2]);

    for (double gantry : {0.0, 17.0, 45.0, 90.0, 133.0, 270.0}) {
        ViewDesc view;
        REQUIRE(view_from_gantry(400.0, 600.0, gantry, 37, 29, 2.1, &view) == Status::ok);
        const Pose pose{3.0, -4.0, 7.0, 2.0, -3.0, 1.5};
        RenderJob job;
        job.grid = &g;
        job.fan = ray_fan_in_ct(view, pose, Vec3(0, 0, 0));
        job.trilinear_step_mm = 0.9;
        for (Method m : {Method::siddon, Method::trilinear}) {
            job.method = m;
            std::vector<float> clipped(37 * 29), whole(37 * 29);
            job.clip = tissue;
            render_image(job, 1, clipped.data());
            job.clip = g.whole();
            render_image(job, 1, whole.data());
            CHECK(std::memcmp(clipped.data(), whole.data(), whole.size() * sizeof(float)) == 0);
            double total = 0;
            for (float v : whole) total += v;
            CHECK(total > 1.0);
        }
    }
}

TEST_CASE("Siddon: box phantom DRRs match the closed form at every gantry angle and random poses") {
    const std::array<int, 3> dims{48, 40, 56};
    const std::array<double, 3> spacing{2.0, 2.5, 1.5};
    const std::array<double, 3> origin{-47.0, -48.75, -41.25};
    const std::array<int, 3> lo{10, 8, 12}, hi{37, 31, 43};
    const auto voxels = box_voxels<std::int16_t>(dims, lo, hi, 0, -1000);  // water box in air
    VolumeDesc desc = describe(dims, spacing, origin, VoxelType::i16_hu, voxels.data());
    const VoxelGrid g = grid_of(desc);
    double blo[3], bhi[3];
    box_extent(g, lo, hi, blo, bhi);
    const Vec3 iso(1.0, -2.0, 0.5);

    std::mt19937 rng(7);
    std::uniform_real_distribution<double> angle(-10.0, 10.0), shift(-15.0, 15.0);
    for (int gantry = 0; gantry < 360; gantry += 15) {
        ViewDesc view;
        REQUIRE(view_from_gantry(500.0, 800.0, gantry, 24, 20, 7.0, &view) == Status::ok);
        const Pose pose{angle(rng), angle(rng), angle(rng), shift(rng), shift(rng), shift(rng)};
        RenderJob job;
        job.grid = &g;
        job.clip = g.whole();
        job.fan = ray_fan_in_ct(view, pose, iso);
        std::vector<float> image(24 * 20);
        render_image(job, 1, image.data());
        for (int b = 0; b < 20; ++b)
            for (int a = 0; a < 24; ++a) {
                const Vec3 p = job.fan.pixel(a, b);
                const double p0[3] = {job.fan.source.x(), job.fan.source.y(), job.fan.source.z()};
                const double p1[3] = {p.x(), p.y(), p.z()};
                const double expected = 0.02 * chord_length(p0, p1, blo, bhi);
                REQUIRE(double(image[b * 24 + a]) == doctest::Approx(expected).epsilon(1e-6).scale(1e-9));
            }
    }
}

TEST_CASE("Siddon: a source far away from a grid of fine voxels still gives the chord length") {
    // 100^3 voxels of 1e-3 mm (y: 1.37e-3) with mu 1, sources up to 1e6 mm away, oblique rays:
    // alpha is measured along the part of the ray inside the grid, so the lattice does not drift.
    const std::array<int, 3> dims{100, 100, 100};
    const std::array<double, 3> spacing{1e-3, 1.37e-3, 1e-3};
    const std::array<double, 3> origin{-0.0495, -0.067815, -0.0495};
    const auto voxels = box_voxels<float>(dims, {0, 0, 0}, {99, 99, 99}, 1.0f, 1.0f);
    const VoxelGrid g = grid_of(describe(dims, spacing, origin, VoxelType::f32_mu, voxels.data()));
    double blo[3], bhi[3];
    box_extent(g, {0, 0, 0}, {99, 99, 99}, blo, bhi);
    std::mt19937 rng(99);
    std::uniform_real_distribution<double> across(-0.05, 0.05), angle(0.2, 1.3);
    for (double distance : {1e3, 1e5, 1e6}) {
        double worst = 0.0;
        for (int n = 0; n < 500; ++n) {
            const double a = angle(rng);
            const double p0[3] = {distance * std::sin(a), across(rng), distance * std::cos(a)};
            const double through[3] = {across(rng), across(rng), across(rng)};
            const double p1[3] = {2.0 * through[0] - p0[0], 2.0 * through[1] - p0[1], 2.0 * through[2] - p0[2]};
            const double expected = chord_length(p0, p1, blo, bhi);
            worst = std::max(worst, std::abs(siddon_line_integral(g, g.whole(), p0, p1) - expected));
        }
        MESSAGE("source at ", distance, " mm: worst error ", worst, " mm in a 0.1 mm cube");
        CHECK(worst < 1e-9);
    }
}
