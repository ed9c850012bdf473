// SPDX-License-Identifier: Apache-2.0
// Stiff geometry through drr.h (issue 5, part 1): whole images of a box of tissue against a
// double-precision reference, pixel by pixel, at gimbal lock (ry = +-90 degrees), with the source
// inside the CT, with detector pixels whose rays run along voxel faces (the classic defect-line
// case), with the CT moved out of every ray, with denormal mu, and along paths of 1e2 to 1e5
// voxels (the float accumulation). Both ray-casting methods and both voxel types, so that the
// kernels drr_render() runs are the ones measured (int16 HU takes the Siddon packet walk where the
// CPU has it; float mu the scalar walk; trilinear its packet kernel): Siddon against the chord
// times mu, trilinear against the exact integral of its interpolant.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "api_support.hpp"

using namespace drr::test;

namespace {

using Vec = std::array<double, 3>;
using Index = std::array<int, 3>;

// Tissue of mu 0.04 per mm: float mu, or HU 1000 with water at the default 0.02 per mm.
constexpr double tissue_mu = 0.04;
constexpr int16_t tissue_hu = 1000;

struct SceneSpec {
    Index dims;
    double spacing;
    Index first, last;  // the tissue's voxels, inclusive; air (mu 0, HU -1000) elsewhere
    int32_t voxel_type = DRR_VOXEL_F32_MU;
    double step_mm = 0.0;           // the trilinear step (0: the spacing)
    float mu = float(tissue_mu);    // float voxels only: the tissue's mu
    double air_threshold_hu = 0.0;  // 0: the library's default
};

// A grid of `spacing` mm centred on the CT origin (the isocentre), voxel centres at
// origin + i * spacing, with a box of tissue.
struct BoxScene {
    SceneSpec spec;
    std::vector<float> mu;  // every voxel's mu, the references' field
    std::vector<float> f32;
    std::vector<int16_t> hu;
    Vec origin{}, lo{}, hi{};  // first voxel centre; the tissue box's faces (mm)
    ContextMemory mem;

    BoxScene(const SceneSpec &s, const drr_view &view) : spec(s), mem(config_for(s, view)) {
        const std::size_t count = std::size_t(s.dims[0]) * s.dims[1] * s.dims[2];
        mu.assign(count, 0.0f);
        for (int a = 0; a < 3; ++a) {
            origin[a] = -0.5 * (s.dims[a] - 1) * s.spacing;
            lo[a] = origin[a] + (s.first[a] - 0.5) * s.spacing;
            hi[a] = origin[a] + (s.last[a] + 0.5) * s.spacing;
        }
        for (int k = s.first[2]; k <= s.last[2]; ++k)
            for (int j = s.first[1]; j <= s.last[1]; ++j)
                for (int i = s.first[0]; i <= s.last[0]; ++i) mu[at(i, j, k)] = float(tissue_mu);
        drr_volume volume;
        std::memset(&volume, 0, sizeof volume);
        volume.struct_size = sizeof volume;
        for (int a = 0; a < 3; ++a) {
            volume.dims[a] = s.dims[a];
            volume.spacing_mm[a] = s.spacing;
            volume.origin_mm[a] = origin[a];
        }
        volume.voxel_type = s.voxel_type;
        volume.air_threshold_hu = s.air_threshold_hu;
        if (s.voxel_type == DRR_VOXEL_I16_HU) {
            hu.resize(count);
            for (std::size_t v = 0; v < count; ++v) hu[v] = mu[v] > 0.0f ? tissue_hu : int16_t(-1000);
            volume.voxels = hu.data();
        } else {
            for (float &m : mu)
                if (m > 0.0f) m = s.mu;
            f32 = mu;
            volume.voxels = f32.data();
        }
        REQUIRE(drr_set_volume(mem.ctx, &volume, origin_point()) == DRR_OK);
        REQUIRE(drr_set_view(mem.ctx, 0, &view) == DRR_OK);
    }

    std::size_t at(int i, int j, int k) const { return (std::size_t(k) * spec.dims[1] + j) * spec.dims[0] + i; }
    double tissue() const { return spec.voxel_type == DRR_VOXEL_I16_HU ? tissue_mu : double(spec.mu); }

    static drr_config config_for(const SceneSpec &s, const drr_view &view) {
        drr_config cfg = make_config(1, 1, view.cols, view.rows, DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR);
        cfg.trilinear_step_mm = s.step_mm;
        return cfg;
    }
};

// x_ct = R^T (x_room - t), R = Rz Ry Rx (degrees), the isocentre at the CT origin.
Vec to_ct(const drr_pose &p, const Vec &x) {
    const double d = M_PI / 180.0;
    const double cx = std::cos(p.rx_deg * d), sx = std::sin(p.rx_deg * d), cy = std::cos(p.ry_deg * d),
                 sy = std::sin(p.ry_deg * d), cz = std::cos(p.rz_deg * d), sz = std::sin(p.rz_deg * d);
    const double r[3][3] = {{cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx},
                            {sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx},
                            {-sy, cy * sx, cy * cx}};
    const Vec y = {x[0] - p.tx_mm, x[1] - p.ty_mm, x[2] - p.tz_mm};
    Vec out{};
    for (int i = 0; i < 3; ++i) out[i] = r[0][i] * y[0] + r[1][i] * y[1] + r[2][i] * y[2];
    return out;
}

// The ray from the source to pixel (a, b) in the CT frame.
struct Ray {
    Vec source, pixel;
    double length() const { return std::hypot(pixel[0] - source[0], pixel[1] - source[1], pixel[2] - source[2]); }
    Vec at(double t) const {
        return {source[0] + t * (pixel[0] - source[0]), source[1] + t * (pixel[1] - source[1]),
                source[2] + t * (pixel[2] - source[2])};
    }
};

Ray ray_in_ct(const drr_view &view, const drr_pose &pose, int a, int b) {
    Vec pixel{};
    for (int i = 0; i < 3; ++i)
        pixel[i] = view.detector_center_mm[i] + (a - 0.5 * (view.cols - 1)) * view.pixel_mm[0] * view.detector_u[i] +
                   (b - 0.5 * (view.rows - 1)) * view.pixel_mm[1] * view.detector_v[i];
    return {to_ct(pose, {view.source_mm[0], view.source_mm[1], view.source_mm[2]}), to_ct(pose, pixel)};
}

// The part [t0, t1] of the ray inside the box [lo, hi]; false when it misses.
bool clip(const Ray &ray, const Vec &lo, const Vec &hi, double *t0, double *t1) {
    *t0 = 0.0;
    *t1 = 1.0;
    for (int i = 0; i < 3; ++i) {
        const double dir = ray.pixel[i] - ray.source[i];
        if (dir == 0.0) {
            if (ray.source[i] < lo[i] || ray.source[i] > hi[i]) return false;
            continue;
        }
        double ta = (lo[i] - ray.source[i]) / dir, tb = (hi[i] - ray.source[i]) / dir;
        if (ta > tb) std::swap(ta, tb);
        *t0 = std::max(*t0, ta);
        *t1 = std::min(*t1, tb);
    }
    return *t1 > *t0;
}

// mu times the length of source -> pixel inside the tissue box, in double.
double closed_form(const BoxScene &scene, const Ray &ray) {
    double t0 = 0.0, t1 = 0.0;
    if (!clip(ray, scene.lo, scene.hi, &t0, &t1)) return 0.0;
    return scene.tissue() * (t1 - t0) * ray.length();
}

// The field the trilinear kernel samples, in double: inside the volume's box, the trilinear
// interpolant of the voxel centres, clamped to the outermost centres; zero outside the box.
double interpolant(const BoxScene &scene, const Vec &x) {
    const SceneSpec &s = scene.spec;
    double w[3];
    int i0[3];
    for (int a = 0; a < 3; ++a) {
        double u = (x[a] - scene.origin[a]) / s.spacing;
        if (u < -0.5 || u > s.dims[a] - 0.5) return 0.0;
        u = std::clamp(u, 0.0, double(s.dims[a] - 1));
        i0[a] = std::min(int(u), std::max(s.dims[a] - 2, 0));
        w[a] = u - i0[a];
    }
    double sum = 0.0;
    for (int c = 0; c < 8; ++c) {
        const int d[3] = {c & 1, (c >> 1) & 1, c >> 2};
        double weight = 1.0;
        int idx[3];
        for (int a = 0; a < 3; ++a) {
            weight *= d[a] ? w[a] : 1.0 - w[a];
            idx[a] = std::min(i0[a] + d[a], s.dims[a] - 1);
        }
        sum += weight * scene.mu[scene.at(idx[0], idx[1], idx[2])];
    }
    return sum;
}

// The exact integral of that field from source to pixel (what the fixed-step kernel approximates
// with its midpoint rule): the ray is cut where it crosses a plane through voxel centres or a face
// of the volume; between cuts the field is a cubic in the ray parameter, which Simpson's rule
// integrates exactly.
double interpolant_integral(const BoxScene &scene, const Ray &ray) {
    const SceneSpec &s = scene.spec;
    std::vector<double> cuts = {0.0, 1.0};
    for (int i = 0; i < 3; ++i) {
        const double dir = ray.pixel[i] - ray.source[i];
        if (dir == 0.0) continue;
        for (double plane = -0.5; plane <= s.dims[i] - 0.5; plane += 0.5) {
            if (plane != -0.5 && plane != s.dims[i] - 0.5 && plane != std::floor(plane)) continue;
            const double t = (scene.origin[i] + s.spacing * plane - ray.source[i]) / dir;
            if (t > 0.0 && t < 1.0) cuts.push_back(t);
        }
    }
    std::sort(cuts.begin(), cuts.end());
    double sum = 0.0;
    for (std::size_t c = 1; c < cuts.size(); ++c) {
        const double t0 = cuts[c - 1], t1 = cuts[c];
        sum += (t1 - t0) / 6.0 *
               (interpolant(scene, ray.at(t0)) + 4.0 * interpolant(scene, ray.at(0.5 * (t0 + t1))) +
                interpolant(scene, ray.at(t1)));
    }
    return sum * ray.length();
}

std::vector<float> render(BoxScene &scene, const drr_view &view, const drr_pose &pose, int32_t method) {
    std::vector<float> image(std::size_t(view.cols) * view.rows, -1.0f);
    REQUIRE(drr_render(scene.mem.ctx, 0, method, &pose, image.data(), image.size()) == DRR_OK);
    return image;
}

const char *name_of(int32_t method, int32_t voxel_type) {
    if (method == DRR_METHOD_SIDDON) return voxel_type == DRR_VOXEL_I16_HU ? "Siddon, int16 HU" : "Siddon, float mu";
    return voxel_type == DRR_VOXEL_I16_HU ? "trilinear, int16 HU" : "trilinear, float mu";
}

// The worst error of a rendered image against its double reference, relative to the thickest
// chord's mu times length (Siddon: the closed form; trilinear: the exact integral of its field,
// so what is left is the midpoint rule's error plus float rounding). Printed: the figures
// docs/robustness.md quotes.
double worst_error(BoxScene &scene, const drr_view &view, const drr_pose &pose, int32_t method) {
    const std::vector<float> image = render(scene, view, pose, method);
    double worst = 0.0, thickest = 0.0;
    for (int b = 0; b < view.rows; ++b)
        for (int a = 0; a < view.cols; ++a) {
            const Ray ray = ray_in_ct(view, pose, a, b);
            const double want =
                method == DRR_METHOD_SIDDON ? closed_form(scene, ray) : interpolant_integral(scene, ray);
            thickest = std::max(thickest, closed_form(scene, ray));
            worst = std::max(worst, std::abs(double(image[std::size_t(b) * view.cols + a]) - want));
        }
    REQUIRE(thickest > 0.0);
    const std::string name = name_of(method, scene.spec.voxel_type);
    MESSAGE(name, ", step ", scene.spec.step_mm, ": worst error ", worst / thickest, " of the thickest chord");
    return worst / thickest;
}

// The uniform box of the image cases: tissue over voxels 4..19 of a 24^3 grid of 2 mm, [-16, 16] mm.
SceneSpec cube(int32_t voxel_type, double step_mm = 0.0) {
    SceneSpec s;
    s.dims = {24, 24, 24};
    s.spacing = 2.0;
    s.first = {4, 4, 4};
    s.last = {19, 19, 19};
    s.voxel_type = voxel_type;
    s.step_mm = step_mm;
    return s;
}

constexpr int32_t voxel_types[] = {DRR_VOXEL_F32_MU, DRR_VOXEL_I16_HU};

}  // namespace

TEST_CASE("Stiff render: gimbal lock (ry = +-90 degrees) matches the closed form" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR)) {
    drr_view view;
    REQUIRE(drr_view_from_gantry(500.0, 800.0, 30.0, 40, 36, 1.6, &view) == DRR_OK);
    for (int32_t type : voxel_types)
        for (double step : {0.0, 0.5}) {
            BoxScene scene(cube(type, step), view);
            for (double ry : {90.0, -90.0}) {
                CAPTURE(type);
                CAPTURE(step);
                CAPTURE(ry);
                const drr_pose pose = {17.0, ry, -23.0, 1.5, -2.0, 0.7};
                // Float images: the sum is rounded once to float (6e-8) on integrals of order 1.
                CHECK(worst_error(scene, view, pose, DRR_METHOD_SIDDON) < 1e-6);
                // The midpoint rule on the interpolant's kinks (at voxel centres: O(step^2)).
                CHECK(worst_error(scene, view, pose, DRR_METHOD_TRILINEAR) < (step == 0.0 ? 1e-2 : 1e-3));
            }
        }
}

TEST_CASE("Stiff render: the source inside the CT integrates only from the source onwards" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR)) {
    drr_view view;
    std::memset(&view, 0, sizeof view);
    const double source[3] = {1.3, -2.2, 4.1}, center[3] = {0.0, 0.0, -400.0};
    for (int i = 0; i < 3; ++i) {
        view.source_mm[i] = source[i];
        view.detector_center_mm[i] = center[i];
    }
    view.detector_u[0] = 1.0;
    view.detector_v[1] = -1.0;
    view.pixel_mm[0] = view.pixel_mm[1] = 8.0;
    view.cols = 30;
    view.rows = 20;
    const drr_pose identity = {0, 0, 0, 0, 0, 0};
    for (int32_t type : voxel_types)
        for (double step : {0.0, 0.5}) {
            CAPTURE(type);
            CAPTURE(step);
            BoxScene scene(cube(type, step), view);
            CHECK(worst_error(scene, view, identity, DRR_METHOD_SIDDON) < 1e-6);
            CHECK(worst_error(scene, view, identity, DRR_METHOD_TRILINEAR) < (step == 0.0 ? 1e-2 : 1e-3));
        }
}

TEST_CASE("Stiff render: rays along voxel faces (pixels on voxel boundaries) leave no defect lines" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR)) {
    // A distant source (nearly parallel rays along z) and 41 x 41 pixels of one voxel's pitch at
    // the isocentre, centred at even mm there: on voxel faces. Every ray runs within a hair of an
    // x face and a y face through the whole volume.
    drr_view view;
    REQUIRE(drr_view_from_gantry(9.0e5, 9.0e5 + 100.0, 0.0, 41, 41, 2.0 * (9.0e5 + 100.0) / 9.0e5, &view) == DRR_OK);
    const drr_pose identity = {0, 0, 0, 0, 0, 0};
    for (int32_t type : voxel_types) {
        CAPTURE(type);
        BoxScene scene(cube(type), view);
        CHECK(worst_error(scene, view, identity, DRR_METHOD_SIDDON) < 1e-6);
        // Rays along z with the step equal to the spacing: each face's ramp has its two kinks one
        // step apart, at the same place in their steps, so the midpoint rule's errors at them
        // cancel; what is left is float rounding.
        CHECK(worst_error(scene, view, identity, DRR_METHOD_TRILINEAR) < 1e-6);
        // Inside the box's faces (pixels 14..26: x and y within +-12 mm) every ray is 32 mm of
        // tissue: the image is flat there, to float rounding (a defect line would be a row or
        // column off by a voxel's worth, 6%).
        for (int32_t method : {DRR_METHOD_SIDDON, DRR_METHOD_TRILINEAR}) {
            CAPTURE(method);
            const std::vector<float> image = render(scene, view, identity, method);
            float lo = 1e30f, hi = 0.0f;
            for (int b = 14; b <= 26; ++b)
                for (int a = 14; a <= 26; ++a) {
                    lo = std::min(lo, image[std::size_t(b) * 41 + a]);
                    hi = std::max(hi, image[std::size_t(b) * 41 + a]);
                }
            const std::string name = name_of(method, type);
            MESSAGE(name, ": flat to ", (hi - lo) / hi, " inside the box");
            CHECK(lo > 0.0f);
            CHECK((hi - lo) / hi < 1e-6);
        }
    }
}

TEST_CASE("Stiff render: a CT moved out of every ray gives an image of exact zeros" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR)) {
    drr_view view;
    REQUIRE(drr_view_from_gantry(1000.0, 1500.0, 0.0, 16, 16, 2.0, &view) == DRR_OK);
    for (int32_t type : voxel_types) {
        BoxScene scene(cube(type), view);
        for (const drr_pose &pose : {drr_pose{0, 0, 0, 5.0e5, 0, 0}, drr_pose{10, -20, 30, 0, -9.0e5, 0}})
            for (int32_t method : {DRR_METHOD_SIDDON, DRR_METHOD_TRILINEAR})
                for (float x : render(scene, view, pose, method)) CHECK(x == 0.0f);
    }
}

TEST_CASE("Stiff render: denormal mu renders finite, non-negative pixels at float's denormal precision" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR)) {
    // 64 times the smallest float per mm: with the air threshold at -1000 HU (only mu 0 is air)
    // the box is tissue, not air. The line integrals (about 2e-42) are themselves denormal floats,
    // whose spacing is 1.4e-45: that, not the walk, bounds the relative error.
    drr_view view;
    REQUIRE(drr_view_from_gantry(500.0, 800.0, 30.0, 20, 18, 3.2, &view) == DRR_OK);
    SceneSpec s = cube(DRR_VOXEL_F32_MU);
    s.mu = std::numeric_limits<float>::denorm_min() * 64.0f;
    s.air_threshold_hu = -1000.0;
    BoxScene scene(s, view);
    const drr_pose pose = {3.0, -4.0, 5.0, 1.0, 2.0, -3.0};
    for (int32_t method : {DRR_METHOD_SIDDON, DRR_METHOD_TRILINEAR}) {
        CAPTURE(method);
        const std::vector<float> image = render(scene, view, pose, method);
        double worst = 0.0, thickest = 0.0;
        for (int b = 0; b < view.rows; ++b)
            for (int a = 0; a < view.cols; ++a) {
                const float x = image[std::size_t(b) * view.cols + a];
                CHECK(std::isfinite(x));
                CHECK(x >= 0.0f);
                const Ray ray = ray_in_ct(view, pose, a, b);
                const double want =
                    method == DRR_METHOD_SIDDON ? closed_form(scene, ray) : interpolant_integral(scene, ray);
                thickest = std::max(thickest, closed_form(scene, ray));
                worst = std::max(worst, std::abs(double(x) - want));
            }
        REQUIRE(thickest > 0.0);
        const std::string name = name_of(method, DRR_VOXEL_F32_MU);
        MESSAGE(name, ", denormal mu: worst error ", worst / thickest, " of the thickest chord (",
                worst / double(std::numeric_limits<float>::denorm_min()), " smallest floats)");
        // Float rounding of the result (half a denormal step, 1.4e-45 / 2e-42 = 7e-4) plus the
        // trilinear kernel's float samples, which are denormal too.
        CHECK(worst / thickest < (method == DRR_METHOD_SIDDON ? 2e-3 : 3e-2));
    }
}

TEST_CASE("Stiff render: float accumulation along paths of 1e2 to 1e5 voxels" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR)) {
    // Rays nearly along x through an N x 3 x 3 bar of 1 mm voxels, every voxel tissue (float
    // mu): the trilinear field is constant inside the volume's box, so both methods must give mu
    // times the chord, and their error is the kernels' own rounding. Then the same bar in air
    // (int16 HU, so that the Siddon packet walk runs where the CPU has it).
    for (int n : {100, 1000, 10000, 100000}) {
        CAPTURE(n);
        drr_view view;
        const double sad = 0.6 * n + 100.0;
        REQUIRE(drr_view_from_gantry(sad, 2.0 * sad, 90.0, 4, 4, 0.4, &view) == DRR_OK);
        const drr_pose identity = {0, 0, 0, 0, 0, 0};
        SceneSpec bar;
        bar.dims = {n, 3, 3};
        bar.spacing = 1.0;
        bar.first = {0, 0, 0};
        bar.last = {n - 1, 2, 2};
        bar.mu = 0.0193f;
        BoxScene filled(bar, view);
        SceneSpec padded = bar;
        padded.dims = {n + 2, 5, 5};
        padded.first = {1, 1, 1};
        padded.last = {n, 3, 3};
        padded.voxel_type = DRR_VOXEL_I16_HU;
        BoxScene in_air(padded, view);
        const struct {
            BoxScene *scene;
            int32_t method;
        } cases[] = {{&filled, DRR_METHOD_SIDDON}, {&filled, DRR_METHOD_TRILINEAR}, {&in_air, DRR_METHOD_SIDDON}};
        for (const auto &c : cases) {
            const std::vector<float> image = render(*c.scene, view, identity, c.method);
            double worst = 0.0;
            for (int b = 0; b < view.rows; ++b)
                for (int a = 0; a < view.cols; ++a) {
                    const double want = closed_form(*c.scene, ray_in_ct(view, identity, a, b));
                    REQUIRE(want > 0.0);
                    worst = std::max(worst, std::abs(double(image[std::size_t(b) * view.cols + a]) - want) / want);
                }
            const std::string name = name_of(c.method, c.scene->spec.voxel_type);
            MESSAGE(name, ", ", n, " voxels: relative error ", worst);
            CHECK(worst < 2e-7);  // a few float roundings of the result
        }
    }
}
