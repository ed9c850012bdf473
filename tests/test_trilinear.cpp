// SPDX-License-Identifier: Apache-2.0
// The trilinear packet kernel against the scalar reference, against Siddon on a smooth phantom,
// against closed forms, and its invariances (packet-mates, thread count, clip box).
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "drr/common/features.hpp"
#include "drr/common/geometry.hpp"
#include "drr/common/render.hpp"
#include "drr/trilinear/trilinear.hpp"
#include "drr/trilinear/trilinear_packet.hpp"
#include "test_support.hpp"

using namespace drr;
using namespace drr::test;

namespace {

// A ray packet from one source towards up to trilinear_packet_rays targets.
struct Packet {
    double source[3];
    double targets[trilinear_packet_rays][3];
};

// Neighbouring rays from a source far outside `centre` +- spread, through it and beyond, like the
// pixels of one tile row.
Packet random_packet(std::mt19937 &rng, double distance, double spread) {
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    Packet p;
    double dir[3], norm = 0.0;
    for (double &v : dir) {
        v = unit(rng);
        norm += v * v;
    }
    norm = std::sqrt(norm);
    double aim[3];
    for (int a = 0; a < 3; ++a) {
        p.source[a] = distance * dir[a] / norm;
        aim[a] = spread * unit(rng);
    }
    const double row[3] = {0.03 * unit(rng), 0.03 * unit(rng), 0.03 * unit(rng)};
    for (int r = 0; r < trilinear_packet_rays; ++r)
        for (int a = 0; a < 3; ++a) {
            const double through = aim[a] + double(r) * row[a] * distance;
            p.targets[r][a] = p.source[a] + 2.0 * (through - p.source[a]);
        }
    return p;
}

// Random voxels: HU with air below -1000 and bone, or mu.
std::vector<std::int16_t> random_hu(std::mt19937 &rng, std::size_t count) {
    std::uniform_int_distribution<int> hu(-1100, 2500);
    std::vector<std::int16_t> v(count);
    for (auto &x : v) x = std::int16_t(hu(rng));
    return v;
}

std::vector<float> random_mu(std::mt19937 &rng, std::size_t count) {
    std::uniform_real_distribution<float> mu(0.0f, 0.05f);
    std::vector<float> v(count);
    for (auto &x : v) x = mu(rng);
    return v;
}

// Packet against reference for many random packets through `g`, with random steps and counts.
// Returns how many rays integrated something.
int check_against_reference(const VoxelGrid &g, const IndexBox &clip, std::mt19937 &rng, double distance,
                            double spread, int packets) {
    std::uniform_real_distribution<double> step(0.2, 2.5);
    std::uniform_int_distribution<int> count(1, trilinear_packet_rays);
    int hits = 0;
    for (int n = 0; n < packets; ++n) {
        const Packet p = random_packet(rng, distance, spread);
        const double s = step(rng) * g.min_spacing();
        const int c = count(rng);
        double got[trilinear_packet_rays];
        trilinear_line_integrals(g, clip, s, p.source, p.targets, c, got);
        for (int r = 0; r < c; ++r) {
            const double expected = trilinear_line_integral(g, clip, s, p.source, p.targets[r]);
            REQUIRE(got[r] == doctest::Approx(expected).epsilon(2e-5).scale(1e-4));
            if (expected == 0.0) REQUIRE(got[r] == 0.0);
            if (expected > 0.0) ++hits;
        }
    }
    return hits;
}

}  // namespace

TEST_CASE("Trilinear: the packet kernel matches the scalar reference on random rays") {
    std::mt19937 rng(2024);
    const std::array<int, 3> dims{37, 29, 23};
    const std::array<double, 3> spacing{1.3, 0.9, 2.1};
    const std::array<double, 3> origin{-20.0, -11.0, -24.0};
    const std::size_t count = std::size_t(dims[0]) * dims[1] * dims[2];
    const auto hu = random_hu(rng, count);
    const auto mu = random_mu(rng, count);
    const VoxelGrid g16 = grid_of(describe(dims, spacing, origin, VoxelType::i16_hu, hu.data()));
    const VoxelGrid g32 = grid_of(describe(dims, spacing, origin, VoxelType::f32_mu, mu.data()));
    REQUIRE(trilinear_packet_supported(g16, 1.0));
    for (const VoxelGrid *g : {&g16, &g32}) {
        // Sources far outside, and sources inside the volume.
        CHECK(check_against_reference(*g, g->whole(), rng, 300.0, 15.0, 300) > 600);
        CHECK(check_against_reference(*g, g->whole(), rng, 10.0, 15.0, 300) > 600);
        // A clip box: the reference skips the same samples.
        const IndexBox clip{{5, 3, 4}, {30, 20, 17}};
        CHECK(check_against_reference(*g, clip, rng, 300.0, 15.0, 200) > 400);
    }
}

TEST_CASE("Trilinear: packets match the reference on thin grids and along the axes") {
    std::mt19937 rng(77);
    // One voxel thick along y, then z; two voxels along x (the least the packet kernel takes).
    for (const std::array<int, 3> dims : {std::array<int, 3>{9, 1, 7}, std::array<int, 3>{6, 8, 1},
                                          std::array<int, 3>{2, 5, 4}, std::array<int, 3>{2, 2, 2}}) {
        const std::size_t count = std::size_t(dims[0]) * dims[1] * dims[2];
        const auto hu = random_hu(rng, count);
        const VoxelGrid g = grid_of(describe(dims, {1.7, 1.1, 1.4}, {-3.0, -2.0, -4.0}, VoxelType::i16_hu, hu.data()));
        CHECK(check_against_reference(g, g.whole(), rng, 40.0, 3.0, 100) > 20);
    }
    // Rays parallel to two axes and to one, through a random volume.
    const std::array<int, 3> dims{12, 10, 14};
    const auto hu = random_hu(rng, std::size_t(12) * 10 * 14);
    const VoxelGrid g = grid_of(describe(dims, {1.0, 1.5, 0.75}, {0.0, 0.0, 0.0}, VoxelType::i16_hu, hu.data()));
    std::uniform_real_distribution<double> inside(-1.0, 16.0);
    for (int n = 0; n < 200; ++n) {
        const double y = inside(rng), z = inside(rng);
        const double source[3] = {-50.0, y, z};
        double targets[trilinear_packet_rays][3];
        for (int r = 0; r < trilinear_packet_rays; ++r) {
            targets[r][0] = 60.0;
            targets[r][1] = y + 0.3 * r * (n % 2);  // n odd: in the x-y plane, parallel to z only
            targets[r][2] = z;
        }
        double got[trilinear_packet_rays];
        trilinear_line_integrals(g, g.whole(), 0.7, source, targets, trilinear_packet_rays, got);
        for (int r = 0; r < trilinear_packet_rays; ++r)
            REQUIRE(got[r] == doctest::Approx(trilinear_line_integral(g, g.whole(), 0.7, source, targets[r]))
                                  .epsilon(2e-5)
                                  .scale(1e-4));
    }
}

TEST_CASE("Trilinear: packets match the reference in a grid of more than 2^24 voxels") {
    // Offsets no longer exact in float: the z term goes through 32-bit integers.
    std::mt19937 rng(31);
    const std::array<int, 3> dims{300, 280, 201};
    const auto hu = random_hu(rng, std::size_t(300) * 280 * 201);
    const VoxelGrid g = grid_of(describe(dims, {0.5, 0.5, 0.6}, {-75.0, -70.0, -60.0}, VoxelType::i16_hu, hu.data()));
    REQUIRE(trilinear_packet_supported(g, 0.5));
    CHECK(check_against_reference(g, g.whole(), rng, 400.0, 40.0, 40) > 100);
}

TEST_CASE("Trilinear: the kernel chosen at run time gives the baseline kernel's bits") {
    std::mt19937 rng(17);
    const std::array<int, 3> dims{33, 27, 31};
    const std::size_t count = std::size_t(33) * 27 * 31;
    const auto hu = random_hu(rng, count);
    const auto mu = random_mu(rng, count);
    const VoxelGrid g16 = grid_of(describe(dims, {1.0, 1.2, 0.8}, {-15.0, -15.0, -13.0}, VoxelType::i16_hu, hu.data()));
    const VoxelGrid g32 = grid_of(describe(dims, {1.0, 1.2, 0.8}, {-15.0, -15.0, -13.0}, VoxelType::f32_mu, mu.data()));
    MESSAGE("AVX2 kernel available: ", trilinear_detail::avx2_kernel_available());
    for (const VoxelGrid *g : {&g16, &g32})
        for (int n = 0; n < 100; ++n) {
            const Packet p = random_packet(rng, n % 2 ? 200.0 : 12.0, 12.0);
            const TrilinearFan chosen = prepare_trilinear_fan(*g, g->whole(), 0.7, p.source);
            TrilinearFan baseline = chosen;
            baseline.wide = false;
            double a[trilinear_packet_rays], b[trilinear_packet_rays];
            trilinear_line_integrals(chosen, p.targets, trilinear_packet_rays, a);
            trilinear_line_integrals(baseline, p.targets, trilinear_packet_rays, b);
            REQUIRE(std::memcmp(a, b, sizeof a) == 0);
        }
}

TEST_CASE("Trilinear: a ray's integral does not depend on its packet-mates") {
    std::mt19937 rng(5);
    const std::array<int, 3> dims{30, 26, 34};
    const auto hu = random_hu(rng, std::size_t(30) * 26 * 34);
    const VoxelGrid g = grid_of(describe(dims, {1.0, 1.2, 0.8}, {-15.0, -15.0, -13.0}, VoxelType::i16_hu, hu.data()));
    const IndexBox clip{{2, 2, 2}, {27, 23, 31}};
    for (int n = 0; n < 200; ++n) {
        const Packet p = random_packet(rng, 200.0, 12.0);
        Packet q = random_packet(rng, 200.0, 12.0);  // other mates from the same source
        std::memcpy(q.source, p.source, sizeof q.source);
        double alone[trilinear_packet_rays], together[trilinear_packet_rays];
        trilinear_line_integrals(g, clip, 0.9, p.source, p.targets, trilinear_packet_rays, together);
        for (int r = 0; r < trilinear_packet_rays; ++r) {
            trilinear_line_integrals(g, clip, 0.9, p.source, p.targets + r, 1, alone + r);
            // Ray r of p at another place among q's rays.
            Packet mixed = q;
            std::memcpy(mixed.targets[(r + 3) % trilinear_packet_rays], p.targets[r], sizeof p.targets[r]);
            double m[trilinear_packet_rays];
            trilinear_line_integrals(g, clip, 0.9, mixed.source, mixed.targets, trilinear_packet_rays, m);
            REQUIRE(std::memcmp(&m[(r + 3) % trilinear_packet_rays], &together[r], sizeof(double)) == 0);
        }
        REQUIRE(std::memcmp(alone, together, sizeof alone) == 0);
    }
}

TEST_CASE("Trilinear: in a volume of constant mu the integral is mu times the chord length") {
    // The clamped field is constant, so every sample is mu and the weights add up to the chord
    // through the volume box: rays from every direction, from outside and from inside.
    const std::array<int, 3> dims{21, 17, 25};
    const std::array<double, 3> spacing{1.25, 2.0, 0.8};
    const std::array<double, 3> origin{-12.0, -16.0, -9.0};
    const float mu = 0.0213f;
    const auto voxels = box_voxels<float>(dims, {0, 0, 0}, {20, 16, 24}, mu, mu);
    const VoxelGrid g = grid_of(describe(dims, spacing, origin, VoxelType::f32_mu, voxels.data()));
    const auto water = box_voxels<std::int16_t>(dims, {0, 0, 0}, {20, 16, 24}, 0, 0);  // HU 0: value 1000
    const VoxelGrid gw = grid_of(describe(dims, spacing, origin, VoxelType::i16_hu, water.data()));
    double lo[3], hi[3];
    box_extent(g, {0, 0, 0}, {20, 16, 24}, lo, hi);
    std::mt19937 rng(99);
    std::uniform_real_distribution<double> step(0.3, 3.0);
    int hits = 0;
    for (double distance : {400.0, 12.0}) {
        for (int n = 0; n < 400; ++n) {
            const Packet p = random_packet(rng, distance, 10.0);
            const double s = step(rng);
            double got[trilinear_packet_rays], got_water[trilinear_packet_rays];
            trilinear_line_integrals(g, g.whole(), s, p.source, p.targets, trilinear_packet_rays, got);
            trilinear_line_integrals(gw, gw.whole(), s, p.source, p.targets, trilinear_packet_rays, got_water);
            for (int r = 0; r < trilinear_packet_rays; ++r) {
                const double chord = chord_length(p.source, p.targets[r], lo, hi);
                REQUIRE(got[r] == doctest::Approx(double(mu) * chord).epsilon(1e-6).scale(1e-9));
                REQUIRE(got_water[r] == doctest::Approx(0.02 * chord).epsilon(1e-6).scale(1e-9));
                if (chord > 0.0) ++hits;
            }
        }
    }
    CHECK(hits > 2000);
}

TEST_CASE("Trilinear agrees with Siddon and the exact integral on a smooth phantom at a quarter-voxel step" *
          doctest::skip(!with_siddon)) {
    // Sum of Gaussians in mu, below 1e-5 of the peak at the faces. Trilinear sampling of the voxel
    // samples approaches the line integral of the smooth field to second order in the spacing;
    // Siddon integrates the piecewise constant voxels, first order per ray (a ray almost parallel to
    // voxel planes keeps its offset from the voxel centres), second order over the image.
    const std::array<int, 3> dims{64, 56, 60};
    const std::array<double, 3> spacing{1.0, 1.25, 1.1};
    const std::array<double, 3> origin{-31.5, -34.375, -32.45};
    const double centres[3][3] = {{0.0, 0.0, 0.0}, {5.0, -4.0, 3.0}, {-4.0, 5.0, -4.0}};
    const double sigma[3] = {7.8, 5.2, 6.5};
    const double peak[3] = {0.02, 0.015, 0.01};
    std::vector<float> voxels(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]);
    for (int k = 0; k < dims[2]; ++k)
        for (int j = 0; j < dims[1]; ++j)
            for (int i = 0; i < dims[0]; ++i) {
                const double x[3] = {origin[0] + i * spacing[0], origin[1] + j * spacing[1], origin[2] + k * spacing[2]};
                double v = 0.0;
                for (int b = 0; b < 3; ++b) {
                    double r2 = 0.0;
                    for (int a = 0; a < 3; ++a) r2 += (x[a] - centres[b][a]) * (x[a] - centres[b][a]);
                    v += peak[b] * std::exp(-0.5 * r2 / (sigma[b] * sigma[b]));
                }
                voxels[(std::size_t(k) * dims[1] + j) * dims[0] + i] = float(v);
            }
    const VoxelGrid g = grid_of(describe(dims, spacing, origin, VoxelType::f32_mu, voxels.data()));
    const int cols = 24, rows = 20;
    double worst_exact = 0.0, siddon_total = 0.0, trilinear_total = 0.0, squared_difference = 0.0, squared_siddon = 0.0;
    for (double gantry : {0.0, 30.0, 90.0, 135.0, 200.0}) {
        ViewDesc view;
        REQUIRE(view_from_gantry(300.0, 450.0, gantry, cols, rows, 1.5, &view) == Status::ok);
        RenderJob job;
        job.grid = &g;
        job.clip = g.whole();
        job.fan = ray_fan_in_ct(view, Pose{5.0, -8.0, 12.0, 1.0, -2.0, 0.5}, Vec3(0, 0, 0));
        job.trilinear_step_mm = 0.25 * g.min_spacing();
        std::vector<float> siddon(cols * rows), trilinear(cols * rows);
        job.method = Method::siddon;
        render_image(job, 1, siddon.data());
        job.method = Method::trilinear;
        render_image(job, 1, trilinear.data());
        // The line integral of the Gaussians themselves, in closed form.
        std::vector<double> exact(cols * rows);
        double peak_pixel = 0.0;
        for (int n = 0; n < cols * rows; ++n) {
            const Vec3 s = job.fan.source;
            const Vec3 u = (job.fan.pixel(n % cols, n / cols) - s).normalized();
            for (int b = 0; b < 3; ++b) {
                const Vec3 w = Vec3(centres[b][0], centres[b][1], centres[b][2]) - s;
                const double d2 = (w - w.dot(u) * u).squaredNorm();
                exact[n] += peak[b] * sigma[b] * std::sqrt(2.0 * 3.14159265358979323846) *
                            std::exp(-0.5 * d2 / (sigma[b] * sigma[b]));
            }
            peak_pixel = std::max(peak_pixel, exact[n]);
        }
        REQUIRE(peak_pixel > 0.3);
        for (int n = 0; n < cols * rows; ++n) {
            worst_exact = std::max(worst_exact, std::abs(trilinear[n] - exact[n]) / std::max(exact[n], 0.1 * peak_pixel));
            siddon_total += siddon[n];
            trilinear_total += trilinear[n];
            squared_difference += (double(trilinear[n]) - siddon[n]) * (double(trilinear[n]) - siddon[n]);
            squared_siddon += double(siddon[n]) * siddon[n];
        }
    }
    MESSAGE("trilinear against the exact integral: worst ", worst_exact);
    MESSAGE("against Siddon: image totals ", trilinear_total / siddon_total - 1.0, ", pixels (rms) ",
            std::sqrt(squared_difference / squared_siddon));
    CHECK(worst_exact < 1e-2);
    CHECK(std::abs(trilinear_total / siddon_total - 1.0) < 3e-3);
    CHECK(std::sqrt(squared_difference / squared_siddon) < 2e-2);
}

TEST_CASE("Trilinear images are bitwise the same for any thread count, with or without clipping") {
    // HU air at exactly -1000 (kernel value 0) around a textured body; image sizes that leave
    // partial tiles and partial packets.
    const std::array<int, 3> dims{44, 38, 30};
    const std::array<int, 3> lo{6, 9, 4}, hi{37, 30, 25};
    std::vector<std::int16_t> voxels(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2], -1000);
    for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
            for (int i = lo[0]; i <= hi[0]; ++i)
                voxels[(std::size_t(k) * dims[1] + j) * dims[0] + i] = std::int16_t((i * 37 + j * 11 + k * 5) % 900 - 300);
    const VoxelGrid g = grid_of(describe(dims, {1.1, 1.3, 1.7}, {-24.0, -24.0, -25.0}, VoxelType::i16_hu, voxels.data()));
    IndexBox tissue;
    REQUIRE(scan_voxels(g, -1000.0, 0.02, &tissue) == Status::ok);
    CHECK(tissue.lo[0] == lo[0]);
    for (double gantry : {0.0, 63.0, 90.0, 211.0}) {
        ViewDesc view;
        REQUIRE(view_from_gantry(500.0, 700.0, gantry, 45, 23, 1.9, &view) == Status::ok);
        RenderJob job;
        job.grid = &g;
        job.method = Method::trilinear;
        job.fan = ray_fan_in_ct(view, Pose{2.0, 3.0, -4.0, 1.0, 0.0, -2.0}, Vec3(0, 0, 0));
        job.trilinear_step_mm = 1.1;
        std::vector<float> reference(45 * 23);
        job.clip = g.whole();
        render_image(job, 1, reference.data());
        double total = 0.0;
        for (float v : reference) total += v;
        CHECK(total > 10.0);
        for (int threads : {1, 2, 3, 5})
            for (bool clipped : {false, true}) {
                job.clip = clipped ? tissue : g.whole();
                std::vector<float> image(45 * 23, -1.0f);
                render_image(job, threads, image.data());
                CHECK(std::memcmp(image.data(), reference.data(), image.size() * sizeof(float)) == 0);
            }
    }
}

TEST_CASE("Trilinear: rays that miss, stop short or have no length give exactly zero") {
    const std::array<int, 3> dims{8, 8, 8};
    const auto voxels = box_voxels<float>(dims, {0, 0, 0}, {7, 7, 7}, 1.0f, 1.0f);
    const VoxelGrid g = grid_of(describe(dims, {1, 1, 1}, {0, 0, 0}, VoxelType::f32_mu, voxels.data()));
    const double source[3] = {-10.0, 3.0, 3.0};
    const double targets[4][3] = {{10.0, 20.0, 3.0},   // passes above
                                  {-5.0, 3.0, 3.0},    // stops before the box
                                  {-10.0, 3.0, 3.0},   // zero length
                                  {20.0, 3.0, 3.0}};   // through: 8 mm
    double got[4];
    trilinear_line_integrals(g, g.whole(), 1.0, source, targets, 4, got);
    CHECK(got[0] == 0.0);
    CHECK(got[1] == 0.0);
    CHECK(got[2] == 0.0);
    CHECK(got[3] == doctest::Approx(8.0).epsilon(1e-6));
    const IndexBox empty;
    trilinear_line_integrals(g, empty, 1.0, source, targets, 4, got);
    CHECK(got[3] == 0.0);
}
