// SPDX-License-Identifier: Apache-2.0
// Stiff and extreme geometry for the exact walk (issue 5, part 1), each case against its closed
// form: rays with zero direction components, along voxel faces and edges, through corners,
// tangent to the volume, missing it by one ulp, starting or ending inside it; volumes of
// 1 x 1 x N, N x N x 1 and one voxel; extreme anisotropy, tiny and huge spacing; HU extremes,
// all-zero and denormal volumes; and the error of long paths (1e2 to 1e5 voxels) against the
// double-precision chord.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "drr/siddon/siddon.hpp"
#include "drr/trilinear/trilinear.hpp"
#include "test_support.hpp"

using namespace drr;
using namespace drr::test;

namespace {

// A uniform volume of mu over its whole grid, and its box in mm; and a patterned copy of the
// same grid (mu times 1.0 to 2.0 in a pattern of period 11), where the integral tells which
// voxels the walk visited, not only how far it went.
struct Uniform {
    std::array<int, 3> dims;
    std::array<double, 3> spacing, origin;
    std::vector<float> voxels, pattern;
    VoxelGrid grid, patterned;
    double lo[3], hi[3];
    Uniform(std::array<int, 3> dims_, std::array<double, 3> spacing_, std::array<double, 3> origin_, float mu)
        : dims(dims_),
          spacing(spacing_),
          origin(origin_),
          voxels(box_voxels<float>(dims, {0, 0, 0}, {dims[0] - 1, dims[1] - 1, dims[2] - 1}, mu, mu)),
          pattern(voxels.size()) {
        grid = grid_of(describe(dims, spacing, origin, VoxelType::f32_mu, voxels.data()));
        box_extent(grid, {0, 0, 0}, {dims[0] - 1, dims[1] - 1, dims[2] - 1}, lo, hi);
        for (int k = 0; k < dims[2]; ++k)
            for (int j = 0; j < dims[1]; ++j)
                for (int i = 0; i < dims[0]; ++i)
                    pattern[index(i, j, k)] = mu * (1.0f + float((3 * i + 5 * j + 7 * k) % 11) / 10.0f);
        patterned = grid_of(describe(dims, spacing, origin, VoxelType::f32_mu, pattern.data()));
    }
    std::size_t index(int i, int j, int k) const { return (std::size_t(k) * dims[1] + j) * dims[0] + i; }
    double integral(const double p0[3], const double p1[3]) const {
        return siddon_line_integral(grid, grid.whole(), p0, p1);
    }
    double expected(const double p0[3], const double p1[3]) const {
        return double(voxels[0]) * chord_length(p0, p1, lo, hi);
    }
    // The patterned volume's integral by an independent walk in double: every plane crossing
    // inside the box, sorted; each segment takes the voxel of its midpoint. A midpoint on a
    // voxel face (a ray along a face) belongs to both sides: bit a of `ties` picks the upper
    // voxel along axis a, so the 8 values of `ties` give every reading the walk may make.
    double reference_walk(const double p0[3], const double p1[3], int ties) const {
        const double len = std::sqrt((p1[0] - p0[0]) * (p1[0] - p0[0]) + (p1[1] - p0[1]) * (p1[1] - p0[1]) +
                                     (p1[2] - p0[2]) * (p1[2] - p0[2]));
        const double chord = chord_length(p0, p1, lo, hi);
        if (chord <= 0.0) return 0.0;
        double t0 = 0.0, t1 = 1.0;  // the part of [0, 1] inside the box
        for (int a = 0; a < 3; ++a) {
            const double d = p1[a] - p0[a];
            if (d == 0.0) continue;
            double ta = (lo[a] - p0[a]) / d, tb = (hi[a] - p0[a]) / d;
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb);
        }
        std::vector<double> cuts = {t0, t1};
        for (int a = 0; a < 3; ++a) {
            const double d = p1[a] - p0[a];
            if (d == 0.0) continue;
            for (int plane = 0; plane <= dims[a]; ++plane) {
                const double t = (origin[a] + (plane - 0.5) * spacing[a] - p0[a]) / d;
                if (t > t0 && t < t1) cuts.push_back(t);
            }
        }
        std::sort(cuts.begin(), cuts.end());
        double sum = 0.0;
        for (std::size_t c = 1; c < cuts.size(); ++c) {
            const double tm = 0.5 * (cuts[c - 1] + cuts[c]);
            int idx[3];
            for (int a = 0; a < 3; ++a) {
                const double u = (p0[a] + tm * (p1[a] - p0[a]) - origin[a]) / spacing[a] + 0.5;
                const double nearest = std::round(u);
                idx[a] = std::abs(u - nearest) < 1e-9 ? int(nearest) - ((ties >> a) & 1 ? 0 : 1) : int(std::floor(u));
                idx[a] = std::clamp(idx[a], 0, dims[a] - 1);
            }
            sum += double(pattern[index(idx[0], idx[1], idx[2])]) * (cuts[c] - cuts[c - 1]) * len;
        }
        return sum;
    }
};

double length(const double p0[3], const double p1[3]) {
    return std::sqrt((p1[0] - p0[0]) * (p1[0] - p0[0]) + (p1[1] - p0[1]) * (p1[1] - p0[1]) +
                     (p1[2] - p0[2]) * (p1[2] - p0[2]));
}

// The worst errors of one test case's chords, relative to mu times the ray's length; printed
// when the case ends (the figures docs/robustness.md quotes).
struct Worst {
    std::string what;
    double siddon = 0.0, trilinear = 0.0, patterned = 0.0;
    explicit Worst(std::string what_) : what(std::move(what_)) {}
    ~Worst() {
        MESSAGE(what, ": worst relative error: Siddon ", siddon, ", trilinear ", trilinear,
                "; Siddon, patterned volume ", patterned);
    }
};

// The walk places crossings to 1e-9 of the ray's length (its fixed-point lattice; measured 7e-13
// at worst). The trilinear reference, at a quarter of the smallest spacing, gives mu times the
// chord too in a uniform volume (its clamped field is constant and its step weights add up to the
// chord): to 1e-12 of mu times the ray's length (measured 3e-15 at worst).
void check_chord(const Uniform &u, const double p0[3], const double p1[3], Worst &worst) {
    const double got = u.integral(p0, p1), want = u.expected(p0, p1), scale = double(u.voxels[0]) * length(p0, p1);
    CHECK(std::isfinite(got));
    CHECK(std::abs(got - want) <= 1e-9 * scale + 1e-300);
    const double sampled = trilinear_line_integral(u.grid, u.grid.whole(), 0.25 * u.grid.min_spacing(), p0, p1);
    CHECK(std::isfinite(sampled));
    CHECK(std::abs(sampled - want) <= 1e-12 * scale + 1e-300);
    worst.siddon = std::max(worst.siddon, std::abs(got - want) / scale);
    worst.trilinear = std::max(worst.trilinear, std::abs(sampled - want) / scale);
    // The patterned volume: the same bound (its mu is at most twice the uniform one's) against
    // the closest of the independent walk's readings.
    const double walked = siddon_line_integral(u.patterned, u.patterned.whole(), p0, p1);
    CHECK(std::isfinite(walked));
    double closest = std::numeric_limits<double>::infinity();
    for (int ties = 0; ties < 8; ++ties) closest = std::min(closest, std::abs(walked - u.reference_walk(p0, p1, ties)));
    CHECK(closest <= 2e-9 * scale + 1e-300);
    worst.patterned = std::max(worst.patterned, closest / scale);
}

}  // namespace

TEST_CASE("Stiff: rays along one or two axes (zero direction components), inside and on the voxel faces") {
    Worst worst("zero direction components");
    const Uniform u({7, 5, 9}, {1.25, 0.5, 2.0}, {-3.0, 1.0, -8.0}, 0.02f);
    // Along x only; along x and y with z fixed; the fixed coordinates inside voxels, on a face
    // between two voxels, on a voxel edge (two faces at once).
    const double inside_y = 2.13, inside_z = -3.7;
    const double face_y = 1.0 + 2 * 0.5 + 0.25, face_z = -8.0 + 3 * 2.0 + 1.0;  // boundaries of the grid
    for (double y : {inside_y, face_y})
        for (double z : {inside_z, face_z}) {
            CAPTURE(y);
            CAPTURE(z);
            const double a[3] = {-20.0, y, z}, b[3] = {20.0, y, z};
            check_chord(u, a, b, worst);
            const double c[3] = {-20.0, y - 10.0, z}, d[3] = {20.0, y + 10.0, z};
            check_chord(u, c, d, worst);
        }
}

TEST_CASE("Stiff: rays through voxel corners, and a face between voxels of different mu") {
    Worst worst("corner diagonal");
    const Uniform u({6, 6, 6}, {1, 1, 1}, {0, 0, 0}, 0.05f);
    // The main diagonal of the grid passes through every voxel corner on it.
    const double a[3] = {-10.5, -10.5, -10.5}, b[3] = {15.5, 15.5, 15.5};
    check_chord(u, a, b, worst);
    // A ray exactly on the face between a slab of mu 1 (x < 2.5) and mu 3 (x > 2.5): it takes one
    // side's value over the whole chord, never a mix or nothing.
    const std::array<int, 3> dims{6, 6, 6};
    const auto halves = box_voxels<float>(dims, {3, 0, 0}, {5, 5, 5}, 3.0f, 1.0f);
    const VoxelGrid g = grid_of(describe(dims, {1, 1, 1}, {0, 0, 0}, VoxelType::f32_mu, halves.data()));
    const double p[3] = {2.5, -4.0, 2.2}, q[3] = {2.5, 9.0, 2.2};
    const double got = siddon_line_integral(g, g.whole(), p, q);
    const double off = std::min(std::abs(got - 1.0 * 6.0), std::abs(got - 3.0 * 6.0)) / 6.0;
    MESSAGE("a face between mu 1 and 3: ", got, ", off the nearer side's value by ", off, " of mu times the length");
    CHECK(off < 1e-9);
}

TEST_CASE("Stiff: rays tangent to the volume, and rays that miss it by one ulp, give zero or the chord") {
    Worst worst("one ulp inside");
    const Uniform u({4, 4, 4}, {2, 2, 2}, {0, 0, 0}, 0.1f);  // box [-1, 7]^3
    // Along the box's top face: the chord lies in the boundary, a set of zero volume. Either
    // answer is right; it must be one of them, finite.
    const double a[3] = {-5.0, 7.0, 3.0}, b[3] = {12.0, 7.0, 3.0};
    const double tangent = u.integral(a, b);
    MESSAGE("along the box's face: ", tangent, " (0 or the chord's ", 0.1 * 8.0, ")");
    CHECK((tangent == 0.0 || std::abs(tangent - 0.1 * 8.0) < 1e-9 * 0.1 * 17.0));
    // One ulp above the face: outside, exactly zero.
    const double above = std::nextafter(7.0, 8.0);
    const double c[3] = {-5.0, above, 3.0}, d[3] = {12.0, above, 3.0};
    CHECK(u.integral(c, d) == 0.0);
    // One ulp inside: the whole chord.
    const double below = std::nextafter(7.0, 6.0);
    const double e[3] = {-5.0, below, 3.0}, f[3] = {12.0, below, 3.0};
    check_chord(u, e, f, worst);
    // Grazing a box edge diagonally, one ulp outside both faces.
    const double g0[3] = {-5.0, above, std::nextafter(-1.0, -2.0)}, g1[3] = {12.0, above, std::nextafter(-1.0, -2.0)};
    CHECK(u.integral(g0, g1) == 0.0);
}

TEST_CASE("Stiff: rays that start, end, or start and end inside the volume integrate only their own part") {
    Worst worst("start or end inside");
    const Uniform u({10, 12, 8}, {2, 1.5, 3}, {-9, -8, -10}, 0.07f);  // box [-10, 10] x [-8.75, 8.75] x [-11.5, 11.5]
    const double inside[3] = {1.3, -2.1, 0.4}, also_inside[3] = {-7.2, 6.6, -9.9}, outside[3] = {40.0, -30.0, 25.0};
    check_chord(u, inside, outside, worst);      // starts inside (a source in the CT)
    check_chord(u, outside, inside, worst);      // ends inside (a detector in the CT)
    check_chord(u, inside, also_inside, worst);  // both: the whole segment, mu times its length
    CHECK(u.expected(inside, also_inside) == doctest::Approx(0.07 * length(inside, also_inside)).epsilon(1e-7));
    // Starting exactly on a voxel corner inside the volume, along a diagonal.
    const double corner[3] = {-9.0 + 2 * 3 - 1, -8.0 + 1.5 * 5 - 0.75, -10.0 + 3 * 4 - 1.5}, away[3] = {30, 31.5, 34.5};
    check_chord(u, corner, away, worst);
}

TEST_CASE("Stiff: volumes of 1 x 1 x N, N x N x 1 and a single voxel") {
    const Uniform line({1, 1, 40}, {1, 1, 1}, {0, 0, 0}, 0.03f), sheet({30, 30, 1}, {1, 1, 1}, {0, 0, 0}, 0.03f),
        voxel({1, 1, 1}, {3, 3, 3}, {0, 0, 0}, 0.03f);
    const double along[2][3] = {{0.1, -0.2, -5.0}, {-0.1, 0.3, 50.0}};
    Worst line_worst("1 x 1 x 40"), sheet_worst("30 x 30 x 1"), voxel_worst("one voxel");
    check_chord(line, along[0], along[1], line_worst);
    const double across[2][3] = {{-5.0, 0.2, 10.0}, {5.0, -0.1, 10.3}};
    check_chord(line, across[0], across[1], line_worst);
    const double through[2][3] = {{3.3, 4.4, -10.0}, {20.1, 17.2, 10.0}};
    check_chord(sheet, through[0], through[1], sheet_worst);
    const double in_plane[2][3] = {{-5.0, 7.3, 0.2}, {40.0, 12.1, -0.3}};
    check_chord(sheet, in_plane[0], in_plane[1], sheet_worst);
    const double corner_to_corner[2][3] = {{-1.5, -1.5, -1.5}, {1.5, 1.5, 1.5}};
    check_chord(voxel, corner_to_corner[0], corner_to_corner[1], voxel_worst);
    const double oblique[2][3] = {{-4.0, 0.3, -0.7}, {4.0, -0.9, 1.1}};
    check_chord(voxel, oblique[0], oblique[1], voxel_worst);
}

TEST_CASE("Stiff: extreme anisotropy (0.1 x 0.1 x 10 mm), tiny (1e-3 mm) and huge (1e3 mm) spacing") {
    const Uniform thin({64, 64, 6}, {0.1, 0.1, 10.0}, {0, 0, 0}, 0.02f),
        tiny({50, 40, 30}, {1e-3, 1e-3, 1e-3}, {0, 0, 0}, 50.0f), huge({20, 20, 20}, {1e3, 1e3, 1e3}, {0, 0, 0}, 1e-5f);
    const double a[2][3] = {{-1.0, 0.37, -20.0}, {7.3, 5.9, 70.0}};
    Worst thin_worst("0.1 x 0.1 x 10 mm"), tiny_worst("1e-3 mm"), huge_worst("1e3 mm");
    check_chord(thin, a[0], a[1], thin_worst);
    const double b[2][3] = {{-0.01, 0.013, 0.011}, {0.06, 0.027, 0.004}};
    check_chord(tiny, b[0], b[1], tiny_worst);
    const double c[2][3] = {{-5e3, 3.3e3, 1.7e3}, {2.4e4, 9.1e3, 1.5e4}};
    check_chord(huge, c[0], c[1], huge_worst);
}

TEST_CASE("Stiff: HU at -32768 and 32767, an all-zero volume and denormal mu") {
    const std::array<int, 3> dims{5, 5, 5};
    const double a[3] = {-10.0, 2.1, 1.9}, b[3] = {10.0, 2.1, 1.9};  // along x, 5 voxels of 1 mm
    for (int16_t hu : {int16_t(-32768), int16_t(32767)}) {
        CAPTURE(hu);
        const std::vector<int16_t> v(125, hu);
        VolumeDesc d = describe(dims, {1, 1, 1}, {0, 0, 0}, VoxelType::i16_hu, v.data());
        d.mu_water_per_mm = 0.02;
        const VoxelGrid g = grid_of(d);
        const double mu = 0.02 * std::max(0.0, 1.0 + hu / 1000.0);  // 0, and 33.767 times water
        const double got = siddon_line_integral(g, g.whole(), a, b);
        if (mu == 0.0) {
            CHECK(got == 0.0);
        } else {
            MESSAGE("HU ", hu, ": relative error ", std::abs(got - mu * 5.0) / (mu * 5.0));
            CHECK(got == doctest::Approx(mu * 5.0).epsilon(1e-7));
        }
    }
    const Uniform zero({5, 5, 5}, {1, 1, 1}, {0, 0, 0}, 0.0f);
    CHECK(zero.integral(a, b) == 0.0);
    const float denormal = std::numeric_limits<float>::denorm_min() * 64.0f;
    const Uniform faint({5, 5, 5}, {1, 1, 1}, {0, 0, 0}, denormal);
    const double got = faint.integral(a, b);
    CHECK(std::isfinite(got));
    // The walk sums in double, where a float denormal is an ordinary number: it keeps the walk's
    // relative precision (measured 6e-14), no flush to zero, no slow path's NaN.
    const double relative = std::abs(got - 5.0 * double(denormal)) / (5.0 * double(denormal));
    MESSAGE("denormal mu: relative error ", relative);
    CHECK(relative <= 1e-9);
}

TEST_CASE("Stiff: long paths, 1e2 to 1e5 voxels, stay within 1e-8 of the double chord (measured 9e-13 to 2.5e-9)") {
    for (int n : {100, 1000, 10000, 100000}) {
        CAPTURE(n);
        const Uniform u({n, 1, 1}, {0.5, 1, 1}, {0, 0, 0}, 0.0193f);
        const double p0[3] = {-10.0, 0.1, -0.2}, p1[3] = {0.5 * n + 10.0, -0.3, 0.4};
        const double want = u.expected(p0, p1), got = u.integral(p0, p1);
        MESSAGE("n = ", n, ": relative error ", std::abs(got - want) / want);
        CHECK(std::abs(got - want) / want < 1e-8);
    }
}
