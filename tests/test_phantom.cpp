// SPDX-License-Identifier: Apache-2.0
// The validation phantoms (firmware_api/phantom: blocks, fine_detail, metal, ct_noise): their
// geometry through closed-form line integrals rendered with Siddon through drr.h, sphere chords,
// plate thicknesses, metal values, and the noise's seeding and statistics. Small grids throughout.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "api_support.hpp"
#include "phantom/blocks.hpp"
#include "phantom/ct_noise.hpp"
#include "phantom/fine_detail.hpp"
#include "phantom/metal.hpp"
#include "phantom/torso.hpp"

using namespace drr::test;
namespace phantom = drr::phantom;
namespace ct = drr::ct;

namespace {

constexpr double mu_water = 0.02;  // DRR_DEFAULT_MU_WATER_PER_MM
constexpr double pi = 3.14159265358979323846;

// mu per mm of a HU value, as drr.h converts int16 voxels.
double mu(double hu) { return mu_water * std::max(0.0, 1.0 + hu / 1000.0); }

std::array<double, 3> centred(const std::array<int, 3> &dims, const std::array<double, 3> &spacing) {
    return {-0.5 * (dims[0] - 1) * spacing[0], -0.5 * (dims[1] - 1) * spacing[1], -0.5 * (dims[2] - 1) * spacing[2]};
}

std::size_t index_of(const ct::Volume &v, int i, int j, int k) {
    return (std::size_t(k) * std::size_t(v.dims[1]) + std::size_t(j)) * std::size_t(v.dims[0]) + std::size_t(i);
}

// Line integrals of an int16 CT along room lines parallel to an axis, by Siddon through drr.h: the
// CT at the identity pose with its point (0, 0, 0) at the isocentre (so room = CT frame), one
// 1 x 1 pixel view per line with the source 2 m before the detector, the whole volume between.
class AxisRays {
public:
    explicit AxisRays(const ct::Volume &ct) : mem_(make_config(2, 1, 1, 1, DRR_FEATURE_SIDDON)) {
        drr_volume vol;
        std::memset(&vol, 0, sizeof vol);
        vol.struct_size = sizeof vol;
        for (int a = 0; a < 3; ++a) {
            vol.dims[a] = ct.dims[a];
            vol.spacing_mm[a] = ct.spacing_mm[a];
            vol.origin_mm[a] = ct.origin_mm[a];
        }
        vol.voxel_type = DRR_VOXEL_I16_HU;
        vol.voxels = ct.i16.data();
        const double iso[3] = {0, 0, 0};
        REQUIRE(drr_set_volume(mem_.ctx, &vol, iso) == DRR_OK);
    }

    // The integral along the line through `point` (mm) parallel to axis `axis` (0 x, 1 y, 2 z).
    double along(int axis, std::array<double, 3> point) {
        drr_view view;
        std::memset(&view, 0, sizeof view);
        // Beam along -axis; u, v the other two axes in the order that makes (u, v, beam) right-handed.
        const int u = (axis + 2) % 3, v = (axis + 1) % 3;
        for (int a = 0; a < 3; ++a) {
            view.source_mm[a] = point[std::size_t(a)] + (a == axis ? 1000.0 : 0.0);
            view.detector_center_mm[a] = point[std::size_t(a)] - (a == axis ? 1000.0 : 0.0);
        }
        view.detector_u[u] = 1.0;
        view.detector_v[v] = 1.0;
        view.pixel_mm[0] = view.pixel_mm[1] = 1.0;
        view.cols = view.rows = 1;
        REQUIRE(drr_set_view(mem_.ctx, 0, &view) == DRR_OK);
        const drr_pose identity = {0, 0, 0, 0, 0, 0};
        float pixel = -1.0f;
        REQUIRE(drr_render(mem_.ctx, 0, DRR_METHOD_SIDDON, &identity, &pixel, 1) == DRR_OK);
        return pixel;
    }

private:
    ContextMemory mem_;
};

}  // namespace

TEST_CASE("Blocks phantom: axis-aligned rays integrate mu_water * (1 + HU/1000) over each block's thickness" *
          needs(DRR_FEATURE_SIDDON)) {
    // Faces lie on multiples of 8 mm, so at 8 mm and on the default 2 mm grid (even dims: voxel
    // boundaries at even mm) they are voxel boundaries and the integrals are the design's, whatever
    // the grid. The rays run at odd mm, off every voxel boundary of both grids. The 2 mm volume
    // just holds the body (320 x 416 x 224 mm), a quarter of the default 256^3.
    for (const double s : {8.0, 2.0}) {
        CAPTURE(s);
        const std::array<int, 3> dims = s == 8.0 ? std::array<int, 3>{64, 64, 64} : std::array<int, 3>{160, 208, 112};
        const ct::Volume v = phantom::make_blocks_phantom(dims, {s, s, s});
        REQUIRE(v.kind == ct::VoxelKind::i16);
        AxisRays rays(v);
        // AP (along z) through body and bone: 208 mm of body, 48 of them bone (z in [-64, -16)).
        CHECK(rays.along(2, {53, -15, 0}) == doctest::Approx(mu(0) * 160 + mu(1200) * 48).epsilon(1e-5));
        // AP through body and lung: lung z in [-40, 72), 112 mm.
        CHECK(rays.along(2, {-71, 101, 0}) == doctest::Approx(mu(0) * 96 + mu(-700) * 112).epsilon(1e-5));
        // Lateral (along x) through body, bone (56 mm) and lung (80 mm): 304 mm in all.
        CHECK(rays.along(0, {0, 21, -27}) == doctest::Approx(mu(0) * 168 + mu(1200) * 56 + mu(-700) * 80).epsilon(1e-5));
        // Lateral through water alone (below both blocks in y).
        CHECK(rays.along(0, {0, -151, 81}) == doctest::Approx(mu(0) * 304).epsilon(1e-5));
        // Head-foot (along y): 400 mm of body, 208 of bone.
        CHECK(rays.along(1, {53, 0, -41}) == doctest::Approx(mu(0) * 192 + mu(1200) * 208).epsilon(1e-5));
        // Outside the body: air only, exactly zero.
        CHECK(rays.along(2, {161, 1, 0}) == 0.0);
    }
}

TEST_CASE("Blocks phantom: each region holds exactly its voxels, none other values") {
    const ct::Volume v = phantom::make_blocks_phantom({64, 64, 64}, {8, 8, 8});
    std::size_t air = 0, water = 0, bone = 0, lung = 0, other = 0;
    for (const std::int16_t hu : v.i16) {
        if (hu == -1000) ++air;
        else if (hu == 0) ++water;
        else if (hu == 1200) ++bone;
        else if (hu == -700) ++lung;
        else ++other;
    }
    // 304 x 400 x 208 mm of body = 38 x 50 x 26 voxels; bone 7 x 26 x 6; lung 10 x 25 x 14.
    CHECK(bone == 7u * 26u * 6u);
    CHECK(lung == 10u * 25u * 14u);
    CHECK(water == 38u * 50u * 26u - bone - lung);
    CHECK(air == 64u * 64u * 64u - 38u * 50u * 26u);
    CHECK(other == 0u);
    CHECK(phantom::block_regions()[1].hu == 1200);
}

TEST_CASE("Detail phantom: plates are their voxel layers thick at any spacing, the line pair two voxels apart") {
    for (const double s : {1.0, 2.0}) {
        CAPTURE(s);
        // A row of voxels along x through the sagittal plate (x from -50) and the line pair (x 20, 20 + 3 voxels),
        // on the grid that the centred 256^3 (1 mm) or 128^3 (2 mm) volume has.
        const double o = s == 1.0 ? -127.5 : -127.0;
        ct::Volume row = phantom::make_detail_phantom({256 / int(s), 1, 1}, {s, s, s}, {o, 30.0 + 0.5 * s, 30.0 + 0.5 * s});
        std::vector<double> at_1500, at_2000;
        for (int i = 0; i < row.dims[0]; ++i) {
            const double x = o + i * s;
            if (row.i16[std::size_t(i)] == 1500) at_1500.push_back(x);
            if (row.i16[std::size_t(i)] == 2000) at_2000.push_back(x);
        }
        // y = 30: in the sagittal plate's y range, not the pair's ([-100, -70)); so a second row at y = -85.
        REQUIRE(at_1500.size() == 1u);
        CHECK(at_1500[0] == doctest::Approx(-50.0 + 0.5 * s));
        CHECK(at_2000.empty());
        ct::Volume pair_row = phantom::make_detail_phantom({256 / int(s), 1, 1}, {s, s, s}, {o, -85.0 + 0.5 * s, 0.5 * s});
        at_2000.clear();
        for (int i = 0; i < pair_row.dims[0]; ++i)
            if (pair_row.i16[std::size_t(i)] == 2000) at_2000.push_back(o + i * s);
        REQUIRE(at_2000.size() == 2u);
        CHECK(at_2000[0] == doctest::Approx(20.0 + 0.5 * s));
        CHECK(at_2000[1] == doctest::Approx(20.0 + 3.5 * s));
        // The coronal plate: two layers along z from z = 70.
        ct::Volume column = phantom::make_detail_phantom({1, 1, 256 / int(s)}, {s, s, s}, {0.5 * s, 0.5 * s, o});
        std::vector<double> at_1000;
        for (int k = 0; k < column.dims[2]; ++k)
            if (column.i16[std::size_t(k)] == 1000) at_1000.push_back(o + k * s);
        REQUIRE(at_1000.size() == 2u);
        CHECK(at_1000[0] == doctest::Approx(70.0 + 0.5 * s));
    }
}

TEST_CASE("Detail phantom: an edge-on plate adds its full width to the water cylinder's chord" * needs(DRR_FEATURE_SIDDON)) {
    // Voxel centres x in {-0.5, 0.5}, y in {79.5, 80.5}, z over the whole 256 mm: the axial plate is the
    // one layer y in [80, 81), x and z in [-60, 60). The ray along z at x = 0.5, y = 80.5 runs inside
    // it: 200 mm of water (the cylinder's partial-volume voxels there are wholly in or out), 120 of
    // them plate at +2000 HU.
    const ct::Volume v = phantom::make_detail_phantom({2, 2, 256}, {1, 1, 1}, {-0.5, 79.5, -127.5});
    AxisRays rays(v);
    CHECK(rays.along(2, {0.5, 80.5, 0}) == doctest::Approx(mu(0) * 80 + mu(2000) * 120).epsilon(1e-5));
    // One layer: at y = 79.5 there is no plate.
    CHECK(rays.along(2, {0.5, 79.5, 0}) == doctest::Approx(mu(0) * 200).epsilon(1e-5));
}

TEST_CASE("Detail phantom: rays through a sphere give its chord, 2 sqrt(r^2 - d^2), to within a quarter voxel" *
          needs(DRR_FEATURE_SIDDON)) {
    // The 6 mm and 3 mm +2000 HU spheres sampled at 0.25 mm in a 16 mm cube of water around each.
    for (const std::size_t which : {std::size_t(4), std::size_t(1)}) {
        const phantom::DetailSphere &sp = phantom::detail_spheres()[which];
        CAPTURE(sp.diameter_mm);
        const double s = 0.25, r = 0.5 * sp.diameter_mm;
        const std::array<double, 3> c = sp.centre_mm;
        const ct::Volume v = phantom::make_detail_phantom({64, 64, 64}, {s, s, s}, {c[0] - 7.875, c[1] - 7.875, c[2] - 7.875});
        AxisRays rays(v);
        for (int axis = 0; axis < 3; ++axis)
            for (const double d : {0.125, 0.125 + 0.25 * std::floor(1.6 * r), 0.125 + 0.25 * std::floor(3.0 * r)}) {
                CAPTURE(axis);
                CAPTURE(d);
                // Offsets to voxel centres (a ray between voxels reads one side's): d (0, 0.4 r,
                // 0.75 r, to the nearest centre) along the next axis, 0.125 mm along the other.
                std::array<double, 3> p = c;
                p[std::size_t((axis + 1) % 3)] += d;
                p[std::size_t((axis + 2) % 3)] += 0.125;
                const double rho2 = d * d + 0.125 * 0.125;
                const double chord = 2.0 * std::sqrt(r * r - rho2);
                // Water over the cube's 16 mm, plus (mu(2000) - mu(0)) over the chord.
                const double measured = (rays.along(axis, p) - mu(0) * 16.0) / (mu(sp.hu) - mu(0));
                CAPTURE(measured);
                CHECK(std::fabs(measured - chord) <= 0.0625);
            }
        // A ray that passes the sphere by: water alone.
        CHECK(rays.along(2, {c[0] + r + 0.625, c[1] + 0.125, c[2]}) == doctest::Approx(mu(0) * 16.0).epsilon(1e-5));
    }
}

TEST_CASE("Detail phantom: every sphere holds its volume's worth of HU on the default 1 mm grid") {
    for (const phantom::DetailSphere &sp : phantom::detail_spheres()) {
        CAPTURE(sp.diameter_mm);
        // 16^3 voxels of the centred 256^3 1 mm grid (centres at half-integers) around the sphere.
        const std::array<double, 3> c = sp.centre_mm;
        const ct::Volume v = phantom::make_detail_phantom({16, 16, 16}, {1, 1, 1}, {c[0] - 7.5, c[1] - 7.5, c[2] - 7.5});
        double sum = 0.0;
        for (const std::int16_t hu : v.i16) sum += hu;  // background water is 0 HU
        const double r = 0.5 * sp.diameter_mm;
        CHECK(sum / sp.hu == doctest::Approx(4.0 / 3.0 * pi * r * r * r).epsilon(0.02));
        // The biggest voxel is the sphere's own HU for the 4 mm and larger ones (a whole voxel inside).
        const std::int16_t top = *std::max_element(v.i16.begin(), v.i16.end());
        if (sp.diameter_mm >= 4) CHECK(top == sp.hu);
        CHECK(top <= sp.hu);
    }
}

TEST_CASE("Detail phantom: the water cylinder's cross-section is pi * 100^2 mm^2 at 1 mm") {
    const ct::Volume v = phantom::make_detail_phantom({256, 1, 256}, {1, 1, 1}, {-127.5, -100.5, -127.5});
    double water = 0.0;  // voxels' water fraction: (HU + 1000) / 1000
    for (const std::int16_t hu : v.i16) water += (hu + 1000.0) / 1000.0;
    CHECK(water == doctest::Approx(pi * 100.0 * 100.0).epsilon(1e-4));
    // Outside its ends (y >= 110) only air.
    const ct::Volume beyond = phantom::make_detail_phantom({256, 1, 256}, {1, 1, 1}, {-127.5, 110.5, -127.5});
    CHECK(std::all_of(beyond.i16.begin(), beyond.i16.end(), [](std::int16_t hu) { return hu == -1000; }));
}

TEST_CASE("Metal phantom: the torso's voxels but near the inserts, titanium +7500 and steel clipped at +32767") {
    // 2 mm voxels on the default grid's centres (odd mm), enough of the chest to hold every insert.
    const std::array<int, 3> dims{72, 80, 88};
    const std::array<double, 3> s{2, 2, 2};
    const ct::Volume metal = phantom::make_metal_phantom(dims, s);
    const ct::Volume torso = phantom::make_torso(dims, s);
    REQUIRE(metal.i16.size() == torso.i16.size());
    // How far a changed voxel's centre may be from an insert's axis: radius + half a voxel diagonal.
    const auto near_insert = [&](const std::array<double, 3> &p) {
        for (const phantom::MetalInsert &m : phantom::metal_inserts()) {
            double ab[3], ap[3], len2 = 0.0, t = 0.0;
            for (int a = 0; a < 3; ++a) {
                ab[a] = m.b_mm[std::size_t(a)] - m.a_mm[std::size_t(a)];
                ap[a] = p[std::size_t(a)] - m.a_mm[std::size_t(a)];
                len2 += ab[a] * ab[a];
                t += ab[a] * ap[a];
            }
            t = len2 > 0 ? std::clamp(t / len2, 0.0, 1.0) : 0.0;
            double d2 = 0.0;
            for (int a = 0; a < 3; ++a) d2 += (ap[a] - t * ab[a]) * (ap[a] - t * ab[a]);
            if (std::sqrt(d2) <= m.radius_mm + std::sqrt(3.0)) return true;
        }
        return false;
    };
    std::size_t changed = 0, metal_voxels = 0, clipped = 0, stray = 0;
    for (int k = 0; k < dims[2]; ++k)
        for (int j = 0; j < dims[1]; ++j)
            for (int i = 0; i < dims[0]; ++i) {
                const std::size_t idx = index_of(metal, i, j, k);
                if (metal.i16[idx] == torso.i16[idx]) continue;
                ++changed;
                if (metal.i16[idx] >= 3000) ++metal_voxels;
                if (metal.i16[idx] == 32767) ++clipped;
                if (!near_insert(metal.point_at({double(i), double(j), double(k)}))) ++stray;
            }
    CHECK(stray == 0u);
    // Two rods of 130 mm (~28 mm^2 cross-section each) and ten screws: hundreds of metal voxels.
    CHECK(metal_voxels > 500u);
    CHECK(changed >= metal_voxels);
    // The marker's centre voxel (and more) lies wholly inside: 40000 HU clipped.
    CHECK(clipped >= 1u);
    CHECK(*std::max_element(metal.i16.begin(), metal.i16.end()) == 32767);
    // A rod voxel clear of the screws (rod at x = 25, z = -77; y = 41 between screws at 35 and 61).
    const std::array<double, 3> o = centred(dims, s);
    const int i = int(std::lround((25 - o[0]) / 2)), j = int(std::lround((41 - o[1]) / 2)), k = int(std::lround((-77 - o[2]) / 2));
    CHECK(metal.i16[index_of(metal, i, j, k)] == 7500);
}

TEST_CASE("CT noise: the same seed gives the same bits, another seed other noise, zero sigma changes nothing") {
    const ct::Volume clean = phantom::make_blocks_phantom({32, 40, 24}, {8, 8, 8});
    ct::Volume a = clean, b = clean, c = clean, zero = clean;
    phantom::add_ct_noise(a, 20.0, 7);
    phantom::add_ct_noise(b, 20.0, 7);
    phantom::add_ct_noise(c, 20.0, 8);
    phantom::add_ct_noise(zero, 0.0, 7);
    CHECK(a.i16 == b.i16);
    CHECK(a.i16 != c.i16);
    CHECK(zero.i16 == clean.i16);
    // Other seeds differ nearly everywhere (equal where two deviates round to the same HU).
    std::size_t same = 0;
    for (std::size_t n = 0; n < a.i16.size(); ++n) same += a.i16[n] == c.i16[n];
    CHECK(same < a.i16.size() / 10);
    ct::Volume f = phantom::make_blocks_phantom({4, 4, 4}, {8, 8, 8});
    f.kind = ct::VoxelKind::f32;
    CHECK_THROWS_AS(phantom::add_ct_noise(f, 20.0, 1), std::invalid_argument);
    CHECK_THROWS_AS(phantom::add_ct_noise(a, -1.0, 1), std::invalid_argument);
    CHECK_THROWS_AS(phantom::add_ct_noise(a, std::nan(""), 1), std::invalid_argument);
}

TEST_CASE("CT noise: in a uniform region its mean is 0 and its sample std sigma (within 10%), Gaussian-like") {
    // The blocks' water beside the lung block: x in [-152, -112), the whole body in y and z.
    const std::array<int, 3> dims{64, 64, 64};
    const std::array<double, 3> s{4, 4, 4};
    ct::Volume v = phantom::make_blocks_phantom(dims, s);
    for (const double sigma : {20.0, 5.0}) {
        CAPTURE(sigma);
        ct::Volume noisy = v;
        phantom::add_ct_noise(noisy, sigma, 1);
        double sum = 0.0, sum2 = 0.0, n = 0.0, within = 0.0;
        for (int k = 0; k < dims[2]; ++k)
            for (int j = 0; j < dims[1]; ++j)
                for (int i = 0; i < dims[0]; ++i) {
                    const std::array<double, 3> p = noisy.point_at({double(i), double(j), double(k)});
                    if (p[0] < -152 || p[0] >= -112 || std::fabs(p[1]) >= 200 || std::fabs(p[2]) >= 104) continue;
                    REQUIRE(v.i16[index_of(v, i, j, k)] == 0);
                    const double hu = noisy.i16[index_of(noisy, i, j, k)];
                    sum += hu;
                    sum2 += hu * hu;
                    n += 1;
                    within += std::fabs(hu) <= sigma;
                }
        REQUIRE(n > 10000);
        const double mean = sum / n, sd = std::sqrt((sum2 - n * mean * mean) / (n - 1));
        CHECK(std::fabs(mean) < 0.05 * sigma);
        CHECK(sd == doctest::Approx(sigma).epsilon(0.1));
        // A Gaussian holds 68.3% within one sigma; rounded to whole HU, |HU| <= sigma means
        // |noise| < sigma + 1/2. Five standard errors of the fraction (about 0.004 here) allowed.
        const double expected = std::erf((sigma + 0.5) / (sigma * std::sqrt(2.0)));
        CHECK(std::fabs(within / n - expected) < 0.02);
    }
}
