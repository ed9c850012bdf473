// SPDX-License-Identifier: Apache-2.0
// Light-field DRRs in the core: slab values, the two-plane mapping, coverage, and images against
// Siddon. Slabs are built here as the slab builder builds them: each (u, v) slice rendered with
// Siddon as a fan of rays from its focal sample.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "drr/common/render.hpp"
#include "drr/lightfield/lightfield.hpp"
#include "drr/lightfield/slab_geometry.hpp"
#include "drr/lightfield/slab_values.hpp"
#include "test_support.hpp"

using namespace drr;
using namespace drr::test;

namespace {

// A smooth body: a sum of Gaussian blobs in mu, float voxels, 40^3 at 4 mm about the origin.
struct SmoothCt {
    std::array<int, 3> dims{40, 40, 40};
    std::vector<float> voxels;
    VoxelGrid grid;
    Vec3 low, high;  // the volume box

    SmoothCt() {
        voxels.resize(std::size_t(dims[0]) * dims[1] * dims[2]);
        const double blobs[3][4] = {{0, 0, 0, 40}, {25, -10, 15, 18}, {-20, 20, -10, 12}};  // centre, sigma
        for (int k = 0; k < dims[2]; ++k)
            for (int j = 0; j < dims[1]; ++j)
                for (int i = 0; i < dims[0]; ++i) {
                    const double p[3] = {-78.0 + 4.0 * i, -78.0 + 4.0 * j, -78.0 + 4.0 * k};
                    double mu = 0;
                    for (const auto &b : blobs) {
                        const double r2 = (p[0] - b[0]) * (p[0] - b[0]) + (p[1] - b[1]) * (p[1] - b[1]) +
                                          (p[2] - b[2]) * (p[2] - b[2]);
                        mu += 0.02 * std::exp(-r2 / (2 * b[3] * b[3]));
                    }
                    voxels[(std::size_t(k) * dims[1] + j) * dims[0] + i] = float(mu);
                }
        grid = grid_of(describe(dims, {4, 4, 4}, {-78, -78, -78}, VoxelType::f32_mu, voxels.data()));
        low = Vec3(-80, -80, -80);
        high = Vec3(80, 80, 80);
    }
};

ViewDesc small_view(double gantry) {
    ViewDesc view;
    REQUIRE(view_from_gantry(600.0, 900.0, gantry, 24, 20, 8.0, &view) == Status::ok);
    return view;
}

const SearchSpace small_search{{-2, -2, -2, -4, -4, -4}, {2, 2, 2, 4, 4, 4}};
const double projected_pitch = 8.0 * 600.0 / 900.0;  // a detector pixel at the isocentre plane

// Every slice of the slab, rendered with Siddon from its focal sample, in slab order.
std::vector<float> build_slab(const VoxelGrid &grid, const SlabGeometry &g, const Vec3 &low, const Vec3 &high) {
    const std::size_t slice = std::size_t(g.s.count) * std::size_t(g.t.count);
    std::vector<float> samples(std::size_t(g.u.count) * std::size_t(g.v.count) * slice);
    const double far_depth = slab_far_depth(g, low, high);
    RenderJob job;
    job.grid = &grid;
    job.clip = grid.whole();
    job.method = Method::siddon;
    for (int iu = 0; iu < g.u.count; ++iu)
        for (int iv = 0; iv < g.v.count; ++iv) {
            job.fan = slab_slice_fan(g, iu, iv, far_depth);
            render_image(job, 2, samples.data() + slab_sample_index(g, iu, iv, 0, 0));
        }
    return samples;
}

// A float32 slab and its f16 and u16 copies (u16 in units of the largest sample / 65535). Two
// leading values stand for the slab header: 16-bit kernels may read the word before a sample.
struct SlabValues {
    std::vector<float> f32;
    float top = 0;
    double scale = 1;
    std::vector<std::uint16_t> f16_storage, u16_storage;

    explicit SlabValues(std::vector<float> samples)
        : f32(std::move(samples)), f16_storage(f32.size() + 2), u16_storage(f32.size() + 2) {
        for (float x : f32) top = std::max(top, x);
        scale = double(top) / 65535.0;
        for (std::size_t n = 0; n < f32.size(); ++n) {
            f16_storage[n + 2] = float_to_half(f32[n]);
            u16_storage[n + 2] = std::uint16_t(std::lround(double(f32[n]) / scale));
        }
    }
    const std::uint16_t *f16() const { return f16_storage.data() + 2; }
    const std::uint16_t *u16() const { return u16_storage.data() + 2; }
};

// The slab of `view` for the smooth CT (search space small_search, pixel-pitch image sampling):
// its geometry into *slab, its samples in every value type returned.
SlabValues planned_slab(const SmoothCt &ct, const ViewDesc &view, Slab *slab) {
    REQUIRE(plan_slab_geometry(view, Vec3(0, 0, 0), small_search, {4.0, projected_pitch}, ct.low, ct.high,
                               &slab->geometry) == Status::ok);
    return SlabValues(build_slab(ct.grid, slab->geometry, ct.low, ct.high));
}

std::vector<float> render(RenderJob job, const ViewDesc &view, const Pose &pose, int threads = 2) {
    job.fan = ray_fan_in_ct(view, pose, Vec3(0, 0, 0));
    std::vector<float> image(std::size_t(view.cols) * std::size_t(view.rows));
    if (job.method == Method::lightfield)
        REQUIRE(plan_lightfield_image(*job.slab, job.fan, &job.lightfield) == Status::ok);
    render_image(job, threads, image.data());
    return image;
}

}  // namespace

TEST_CASE("Slab values: every half converts to float and back unchanged, floats round to nearest even") {
    for (std::uint32_t h = 0; h < 65536; ++h) {
        const float f = half_to_float(std::uint16_t(h));
        if (std::isnan(f)) {
            CHECK(std::isnan(half_to_float(float_to_half(f))));
            continue;
        }
        REQUIRE(float_to_half(f) == h);
    }
    CHECK(half_to_float(0x3c00) == 1.0f);
    CHECK(half_to_float(0x0001) == std::ldexp(1.0f, -24));  // smallest subnormal
    CHECK(half_to_float(0x7bff) == 65504.0f);
    CHECK(float_to_half(1.0f + std::ldexp(1.0f, -11)) == 0x3c00);      // tie: to even (down)
    CHECK(float_to_half(1.0f + 3 * std::ldexp(1.0f, -11)) == 0x3c02);  // tie: to even (up)
    CHECK(float_to_half(std::ldexp(1.0f, -25)) == 0x0000);             // subnormal tie: to even
    CHECK(float_to_half(3 * std::ldexp(1.0f, -25)) == 0x0002);
    CHECK(float_to_half(65520.0f) == 0x7c00);  // rounds beyond the largest half
    CHECK(float_to_half(65519.0f) == 0x7bff);
}

TEST_CASE("Slab geometry: planes parallel to the detector, through the source and the isocentre") {
    const SmoothCt ct;
    const ViewDesc view = small_view(30.0);
    SlabGeometry g;
    REQUIRE(plan_slab_geometry(view, Vec3(0, 0, 0), small_search, {4.0, projected_pitch}, ct.low, ct.high, &g) ==
            Status::ok);
    const Vec3 u(view.detector_u[0], view.detector_u[1], view.detector_u[2]);
    const Vec3 v(view.detector_v[0], view.detector_v[1], view.detector_v[2]);
    CHECK(std::abs(g.normal.dot(u)) < 1e-15);
    CHECK(std::abs(g.normal.dot(v)) < 1e-15);
    CHECK(g.normal.dot(Vec3(view.detector_center_mm[0], view.detector_center_mm[1], view.detector_center_mm[2]) -
                       g.focal_origin) > 0.0);
    CHECK((g.focal_origin - Vec3(view.source_mm[0], view.source_mm[1], view.source_mm[2])).norm() == 0.0);
    CHECK(g.image_origin.norm() == 0.0);
    // u = 0 is a sample (the source at rest); rotations of +-2 degrees move it by 600 x 2 degrees.
    const double u_zero = -g.u.first / g.u.step;
    CHECK(std::abs(u_zero - std::round(u_zero)) < 1e-12);
    const double swing = 600.0 * std::sin(2.0 * 3.14159265358979 / 180.0) + 4.0;
    CHECK(g.u.first <= -swing - g.u.step * 0.99);
    CHECK(g.u.first >= -swing - g.u.step * 2.01);  // one sample of margin, and nothing beyond
    CHECK(g.s.step == projected_pitch);
    CHECK(g.s.count >= 24);
    CHECK(g.s.count < 24 + 12);
}

TEST_CASE("Slab geometry: a line maps to (u, v, s, t) and back through the same points") {
    const SmoothCt ct;
    SlabGeometry g;
    REQUIRE(plan_slab_geometry(small_view(110.0), Vec3(3, -2, 5), small_search, {4.0, 2.0}, ct.low, ct.high, &g) ==
            Status::ok);
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> iu(0, g.u.count - 1), iv(0, g.v.count - 1), is(0, g.s.count - 1),
        it(0, g.t.count - 1);
    for (int n = 0; n < 200; ++n) {
        const int k[4] = {iu(rng), iv(rng), is(rng), it(rng)};
        Vec3 focal, image;
        slab_sample_line(g, k[0], k[1], k[2], k[3], &focal, &image);
        // From a point before the focal plane to one beyond the image plane on the same line.
        SlabRay r;
        REQUIRE(slab_ray_of_line(g, focal - 0.3 * (image - focal), image + 1.7 * (image - focal), &r));
        CHECK(r.u == doctest::Approx(g.u.first + k[0] * g.u.step).epsilon(1e-12));
        CHECK(std::abs(r.v - (g.v.first + k[1] * g.v.step)) < 1e-9);
        CHECK(std::abs(r.s - (g.s.first + k[2] * g.s.step)) < 1e-9);
        CHECK(std::abs(r.t - (g.t.first + k[3] * g.t.step)) < 1e-9);
    }
    // A line away from the detector side has no slab coordinates.
    Vec3 focal, image;
    slab_sample_line(g, 1, 1, 1, 1, &focal, &image);
    SlabRay r;
    CHECK_FALSE(slab_ray_of_line(g, image, focal, &r));
}

TEST_CASE("Slab geometry: bad search spaces and samplings, and volumes not between source and detector") {
    const SmoothCt ct;
    const ViewDesc view = small_view(0.0);
    SlabGeometry g;
    SearchSpace reversed = small_search;
    reversed.lo[3] = 5.0;
    CHECK(plan_slab_geometry(view, Vec3(0, 0, 0), reversed, {4, 2}, ct.low, ct.high, &g) == Status::argument);
    SearchSpace nan = small_search;
    nan.hi[1] = std::nan("");
    CHECK(plan_slab_geometry(view, Vec3(0, 0, 0), nan, {4, 2}, ct.low, ct.high, &g) == Status::not_finite);
    CHECK(plan_slab_geometry(view, Vec3(0, 0, 0), small_search, {0, 2}, ct.low, ct.high, &g) == Status::argument);
    CHECK(plan_slab_geometry(view, Vec3(0, 0, 0), small_search, {4, 1e-9}, ct.low, ct.high, &g) == Status::argument);
    // A volume reaching the source: its lines' integrals are not the pixels' segments.
    CHECK(plan_slab_geometry(view, Vec3(0, 0, 0), small_search, {4, 2}, ct.low, Vec3(80, 80, 620), &g) ==
          Status::geometry);
}

TEST_CASE("Light field: at the identity pose every pixel reads its own slab sample, exactly") {
    const SmoothCt ct;
    const ViewDesc view = small_view(30.0);
    Slab slab;
    REQUIRE(plan_slab_geometry(view, Vec3(0, 0, 0), small_search, {4.0, projected_pitch}, ct.low, ct.high,
                               &slab.geometry) == Status::ok);
    const SlabGeometry &g = slab.geometry;
    const std::vector<float> samples = build_slab(ct.grid, g, ct.low, ct.high);
    slab.samples = samples.data();
    RenderJob job;
    job.grid = &ct.grid;
    job.method = Method::lightfield;
    job.slab = &slab;
    const std::vector<float> image = render(job, view, Pose{0, 0, 0, 0, 0, 0});
    const int iu = int(std::lround(-g.u.first / g.u.step)), iv = int(std::lround(-g.v.first / g.v.step));
    // Pixel (0, 0) anchors the image lattice: its sample is k_lo steps above the first.
    SlabRay anchor;
    const RayFan fan = ray_fan_in_ct(view, Pose{0, 0, 0, 0, 0, 0}, Vec3(0, 0, 0));
    REQUIRE(slab_ray_of_line(g, fan.source, fan.pixel(0, 0), &anchor));
    const int s0 = int(std::lround((anchor.s - g.s.first) / g.s.step));
    const int t0 = int(std::lround((anchor.t - g.t.first) / g.t.step));
    double largest = 0;
    for (int b = 0; b < view.rows; ++b)
        for (int a = 0; a < view.cols; ++a) {
            const float stored = samples[slab_sample_index(g, iu, iv, s0 + a, t0 + b)];
            REQUIRE(image[std::size_t(b) * view.cols + a] == stored);
            largest = std::max(largest, double(stored));
        }
    CHECK(largest > 1.0);

    // And the slab's whole lines agree with Siddon's source-to-pixel segments.
    RenderJob siddon = job;
    siddon.method = Method::siddon;
    siddon.clip = ct.grid.whole();
    const std::vector<float> exact = render(siddon, view, Pose{0, 0, 0, 0, 0, 0});
    for (std::size_t p = 0; p < image.size(); ++p) CHECK(std::abs(image[p] - exact[p]) <= 1e-5f * float(largest));
}

TEST_CASE("Light field: poses inside the search space match Siddon to interpolation error, in every value type") {
    const SmoothCt ct;
    const ViewDesc view = small_view(60.0);
    Slab slab;
    const SlabValues values = planned_slab(ct, view, &slab);
    const std::vector<float> &f32 = values.f32;
    const std::uint16_t *f16 = values.f16(), *u16 = values.u16();
    const float top = values.top;
    const double scale = values.scale;

    RenderJob lf;
    lf.grid = &ct.grid;
    lf.method = Method::lightfield;
    lf.slab = &slab;
    RenderJob siddon = lf;
    siddon.method = Method::siddon;
    siddon.clip = ct.grid.whole();
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> angle(-2.0, 2.0), shift(-4.0, 4.0);
    double squared = 0;
    std::size_t pixels = 0;
    for (int n = 0; n < 6; ++n) {
        const Pose pose{angle(rng), angle(rng), angle(rng), shift(rng), shift(rng), shift(rng)};
        const std::vector<float> exact = render(siddon, view, pose);
        slab.type = SlabValueType::f32;
        slab.samples = f32.data();
        const std::vector<float> full = render(lf, view, pose);
        for (std::size_t p = 0; p < full.size(); ++p, ++pixels)
            squared += double(full[p] - exact[p]) * double(full[p] - exact[p]);
        // The 16-bit types differ from float samples by their rounding alone: weights sum to 1.
        slab.type = SlabValueType::u16;
        slab.samples = u16;
        slab.scale = scale;
        const std::vector<float> units = render(lf, view, pose);
        slab.type = SlabValueType::f16;
        slab.samples = f16;
        const std::vector<float> half = render(lf, view, pose);
        for (std::size_t p = 0; p < full.size(); ++p) {
            REQUIRE(std::abs(units[p] - full[p]) <= 0.5 * scale + 1e-6 * top);
            REQUIRE(std::abs(half[p] - full[p]) <= std::ldexp(double(top), -11) + 1e-6 * top);
        }
        // Images are the same at any thread count.
        const std::vector<float> one = render(lf, view, pose, 1), three = render(lf, view, pose, 3);
        CHECK(std::memcmp(one.data(), three.data(), one.size() * sizeof(float)) == 0);
    }
    // Siddon's voxel staircase (rays along voxel planes) is what interpolation misses most: PSNR
    // over 40 dB at pixel-pitch sampling of 4 mm voxels (measured: 46.7 dB; trilinear differs
    // from Siddon about as much).
    const double rmse = std::sqrt(squared / double(pixels));
    CHECK(20.0 * std::log10(double(top) / rmse) > 40.0);
}

TEST_CASE("Light field: poses whose rays stay in the slab render, those that leave it are out of range") {
    const SmoothCt ct;
    const ViewDesc view = small_view(0.0);
    const auto planner = [&](const SearchSpace &search, Slab *slab) {
        REQUIRE(plan_slab_geometry(view, Vec3(0, 0, 0), search, {4.0, projected_pitch}, ct.low, ct.high,
                                   &slab->geometry) == Status::ok);
        return [slab, &view](const Pose &pose) {
            LightfieldImage image;
            return plan_lightfield_image(*slab, ray_fan_in_ct(view, pose, Vec3(0, 0, 0)), &image);
        };
    };
    Slab full;
    const auto in_full = planner(small_search, &full);
    for (int corner = 0; corner < 64; ++corner) {
        double p[6];
        for (int a = 0; a < 6; ++a) p[a] = (corner >> a) & 1 ? small_search.hi[a] : small_search.lo[a];
        CHECK(in_full(Pose{p[0], p[1], p[2], p[3], p[4], p[5]}) == Status::ok);
    }
    CHECK(in_full(Pose{0, 0, 0, 30, 0, 0}) == Status::range);
    CHECK(in_full(Pose{0, 12, 0, 0, 0, 0}) == Status::range);

    // Translations only (gantry 0: x along u, y against v): the slab's edge lies between one and
    // two image samples beyond the bound, as the rays shift by the translation itself.
    Slab shifts;
    const SearchSpace translations{{0, 0, 0, -4, -4, -4}, {0, 0, 0, 4, 4, 4}};
    const auto in_shifts = planner(translations, &shifts);
    const double step = shifts.geometry.s.step;
    for (int axis : {3, 4})
        for (double sign : {-1.0, 1.0}) {
            double p[6] = {0, 0, 0, 0, 0, 0};
            p[axis] = sign * (4.0 + step - 1e-6);
            CHECK(in_shifts(Pose{p[0], p[1], p[2], p[3], p[4], p[5]}) == Status::ok);
            p[axis] = sign * (4.0 + 2.0 * step + 1e-6);
            CHECK(in_shifts(Pose{p[0], p[1], p[2], p[3], p[4], p[5]}) == Status::range);
        }
    // A rotation about y only: it swings the source along u by 600 sin(angle); the focal grid ends
    // between one and two focal samples beyond that.
    Slab swings;
    const SearchSpace about_y{{0, -2, 0, 0, 0, 0}, {0, 2, 0, 0, 0, 0}};
    const auto in_swings = planner(about_y, &swings);
    const double focal = swings.geometry.u.step;
    const auto angle_for = [](double u) { return std::asin(u / 600.0) * 180.0 / 3.14159265358979; };
    const double swing = 600.0 * std::sin(2.0 * 3.14159265358979 / 180.0);
    CHECK(in_swings(Pose{0, angle_for(swing + focal * 0.999), 0, 0, 0, 0}) == Status::ok);
    CHECK(in_swings(Pose{0, angle_for(swing + focal * 2.001), 0, 0, 0, 0}) == Status::range);
    CHECK(in_swings(Pose{0, -angle_for(swing + focal * 2.001), 0, 0, 0, 0}) == Status::range);
}

TEST_CASE("Light field: the AVX2 kernel gives the scalar kernel's bits, in every value type") {
    if (!lightfield_detail::avx2_kernel_available()) return;  // nothing to compare on this CPU
    const SmoothCt ct;
    // 21 columns: blocks of 8 and a scalar tail in every row.
    ViewDesc view;
    REQUIRE(view_from_gantry(600.0, 900.0, 30.0, 21, 19, 8.0, &view) == Status::ok);
    Slab slab;
    const SlabValues values = planned_slab(ct, view, &slab);
    const std::vector<float> &f32 = values.f32;
    const std::uint16_t *f16 = values.f16(), *u16 = values.u16();
    const double scale = values.scale;
    const struct {
        SlabValueType type;
        const void *samples;
        double scale;
    } kinds[3] = {
        {SlabValueType::f32, f32.data(), 1.0}, {SlabValueType::f16, f16, 1.0}, {SlabValueType::u16, u16, scale}};
    RenderJob lf;
    lf.grid = &ct.grid;
    lf.method = Method::lightfield;
    lf.slab = &slab;
    std::mt19937 rng(11);
    // Beyond the search space too, up to where coverage ends: the clamps and the snapped weights.
    std::uniform_real_distribution<double> angle(-3.0, 3.0), shift(-6.0, 6.0);
    int compared = 0;
    for (int n = 0; n < 40; ++n) {
        const Pose pose = n == 0 ? Pose{0, 0, 0, 0, 0, 0}
                                 : Pose{angle(rng), angle(rng), angle(rng), shift(rng), shift(rng), shift(rng)};
        lf.fan = ray_fan_in_ct(view, pose, Vec3(0, 0, 0));
        if (plan_lightfield_image(slab, lf.fan, &lf.lightfield) != Status::ok) continue;
        REQUIRE(lf.lightfield.wide);
        for (const auto &kind : kinds) {
            slab.type = kind.type;
            slab.samples = kind.samples;
            slab.scale = kind.scale;
            std::vector<float> wide(std::size_t(view.cols) * view.rows), scalar(wide.size());
            lf.lightfield.wide = true;
            render_image(lf, 2, wide.data());
            lf.lightfield.wide = false;
            render_image(lf, 2, scalar.data());
            lf.lightfield.wide = true;
            REQUIRE(std::memcmp(wide.data(), scalar.data(), wide.size() * sizeof(float)) == 0);
        }
        ++compared;
    }
    CHECK(compared >= 20);
}
