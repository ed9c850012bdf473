// Stiff geometry through drr.h (issue 5, part 1): whole images of a uniform box against the
// closed form, pixel by pixel, at gimbal lock (ry = +-90 degrees), with the source inside the CT,
// with detector pixels whose rays run along voxel faces (the classic defect-line case), and with
// the CT moved out of every ray. Both ray-casting methods: Siddon against the chord times mu,
// trilinear against the exact integral of its interpolant, at the voxel spacing's step and 0.5 mm.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "api_support.hpp"

using namespace drr::test;

namespace {

constexpr int n = 24;
constexpr double spacing = 2.0;
constexpr float mu = 0.02f;

drr_config trilinear_config(const drr_view &view, double step_mm) {
    drr_config cfg = make_config(1, 1, view.cols, view.rows, DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR);
    cfg.trilinear_step_mm = step_mm;
    return cfg;
}

// A box of mu over voxels 4..19 on every axis of a 24^3 grid of 2 mm centred on the origin
// (voxel i is centred at -23 + 2i mm and fills +-1 mm): the box spans [-16, 16] mm.
struct Box {
    std::vector<float> voxels = std::vector<float>(std::size_t(n) * n * n, 0.0f);
    double lo = -23.0 + 2.0 * 4 - 1.0, hi = -23.0 + 2.0 * 19 + 1.0;  // mm, every axis
    ContextMemory mem;

    // step_mm: the trilinear step (0: the voxel spacing, 2 mm).
    explicit Box(const drr_view &view, double step_mm = 0.0) : mem(trilinear_config(view, step_mm)) {
        for (int k = 4; k < 20; ++k)
            for (int j = 4; j < 20; ++j)
                for (int i = 4; i < 20; ++i) voxels[(std::size_t(k) * n + j) * n + i] = mu;
        const drr_volume volume = describe_volume(n, spacing, DRR_VOXEL_F32_MU, voxels.data());
        REQUIRE(drr_set_volume(mem.ctx, &volume, origin_point()) == DRR_OK);
        REQUIRE(drr_set_view(mem.ctx, 0, &view) == DRR_OK);
    }
};

using Vec = std::array<double, 3>;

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
};

Ray ray_in_ct(const drr_view &view, const drr_pose &pose, int a, int b) {
    Vec pixel{};
    for (int i = 0; i < 3; ++i)
        pixel[i] = view.detector_center_mm[i] + (a - 0.5 * (view.cols - 1)) * view.pixel_mm[0] * view.detector_u[i] +
                   (b - 0.5 * (view.rows - 1)) * view.pixel_mm[1] * view.detector_v[i];
    return {to_ct(pose, {view.source_mm[0], view.source_mm[1], view.source_mm[2]}), to_ct(pose, pixel)};
}

// mu times the length of source -> pixel inside the box, in double.
double closed_form(const Box &box, const drr_view &view, const drr_pose &pose, int a, int b) {
    const Ray ray = ray_in_ct(view, pose, a, b);
    const Vec &s = ray.source, &e = ray.pixel;
    double t0 = 0.0, t1 = 1.0;
    for (int i = 0; i < 3; ++i) {
        const double dir = e[i] - s[i];
        if (dir == 0.0) {
            if (s[i] < box.lo || s[i] > box.hi) return 0.0;
            continue;
        }
        double ta = (box.lo - s[i]) / dir, tb = (box.hi - s[i]) / dir;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    if (t1 <= t0) return 0.0;
    return double(mu) * (t1 - t0) * ray.length();
}

// The trilinear interpolant of the box's voxels at x (CT frame, mm), in double; zero beyond the
// outermost voxel centres (air there anyway).
double interpolant(const Box &box, const Vec &x) {
    double u[3], w[3];
    int i0[3];
    for (int a = 0; a < 3; ++a) {
        u[a] = (x[a] + 23.0) / spacing;
        if (u[a] < 0.0 || u[a] > n - 1) return 0.0;
        i0[a] = std::min(int(u[a]), n - 2);
        w[a] = u[a] - i0[a];
    }
    double sum = 0.0;
    for (int c = 0; c < 8; ++c) {
        const int di = c & 1, dj = (c >> 1) & 1, dk = c >> 2;
        const double weight = (di ? w[0] : 1 - w[0]) * (dj ? w[1] : 1 - w[1]) * (dk ? w[2] : 1 - w[2]);
        sum += weight * box.voxels[(std::size_t(i0[2] + dk) * n + i0[1] + dj) * n + i0[0] + di];
    }
    return sum;
}

// The exact integral of the trilinear interpolant from source to pixel (what the fixed-step
// kernel approximates with its midpoint rule): the ray is cut where it crosses a plane through
// voxel centres; between cuts the interpolant is a cubic in the ray parameter, which Simpson's
// rule integrates exactly.
double interpolant_integral(const Box &box, const drr_view &view, const drr_pose &pose, int a, int b) {
    const Ray ray = ray_in_ct(view, pose, a, b);
    const Vec &s = ray.source, &e = ray.pixel;
    std::vector<double> cuts = {0.0, 1.0};
    for (int i = 0; i < 3; ++i) {
        if (e[i] == s[i]) continue;
        for (int plane = 0; plane < n; ++plane) {
            const double t = (-23.0 + spacing * plane - s[i]) / (e[i] - s[i]);
            if (t > 0.0 && t < 1.0) cuts.push_back(t);
        }
    }
    std::sort(cuts.begin(), cuts.end());
    const auto at = [&](double t) {
        return interpolant(box, {s[0] + t * (e[0] - s[0]), s[1] + t * (e[1] - s[1]), s[2] + t * (e[2] - s[2])});
    };
    double sum = 0.0;
    for (std::size_t c = 1; c < cuts.size(); ++c) {
        const double t0 = cuts[c - 1], t1 = cuts[c];
        sum += (t1 - t0) / 6.0 * (at(t0) + 4.0 * at(0.5 * (t0 + t1)) + at(t1));
    }
    return sum * ray.length();
}

// The worst error of a rendered image against its double reference, relative to the thickest
// chord: Siddon against the closed form, trilinear against the exact integral of its interpolant
// (so what is left is the midpoint rule's error plus float rounding).
double worst_error(Box &box, const drr_view &view, const drr_pose &pose, int32_t method) {
    std::vector<float> image(std::size_t(view.cols) * view.rows, -1.0f);
    REQUIRE(drr_render(box.mem.ctx, 0, method, &pose, image.data(), image.size()) == DRR_OK);
    double worst = 0.0, thickest = 0.0;
    for (int b = 0; b < view.rows; ++b)
        for (int a = 0; a < view.cols; ++a) {
            const double want = method == DRR_METHOD_SIDDON ? closed_form(box, view, pose, a, b)
                                                            : interpolant_integral(box, view, pose, a, b);
            thickest = std::max(thickest, closed_form(box, view, pose, a, b));
            worst = std::max(worst, std::abs(double(image[std::size_t(b) * view.cols + a]) - want));
        }
    REQUIRE(thickest > 0.0);
    // The figures docs/robustness.md quotes.
    const std::string name = method == DRR_METHOD_SIDDON ? "Siddon" : "trilinear";
    MESSAGE(name, ": worst error ", worst / thickest, " of the thickest chord");
    return worst / thickest;
}

}  // namespace

TEST_CASE("Stiff render: gimbal lock (ry = +-90 degrees) matches the closed form") {
    drr_view view;
    REQUIRE(drr_view_from_gantry(500.0, 800.0, 30.0, 40, 36, 1.6, &view) == DRR_OK);
    for (double step : {0.0, 0.5}) {
        Box box(view, step);
        for (double ry : {90.0, -90.0}) {
            CAPTURE(ry);
            CAPTURE(step);
            const drr_pose pose = {17.0, ry, -23.0, 1.5, -2.0, 0.7};
            // Float images: the sum is rounded once to float (6e-8) on integrals of order 1.
            CHECK(worst_error(box, view, pose, DRR_METHOD_SIDDON) < 1e-6);
            // The midpoint rule on the interpolant's kinks (at voxel centres: O(step^2)).
            CHECK(worst_error(box, view, pose, DRR_METHOD_TRILINEAR) < (step == 0.0 ? 1e-2 : 1e-3));
        }
    }
}

TEST_CASE("Stiff render: the source inside the CT integrates only from the source onwards") {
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
    for (double step : {0.0, 0.5}) {
        CAPTURE(step);
        Box box(view, step);
        CHECK(worst_error(box, view, identity, DRR_METHOD_SIDDON) < 1e-6);
        CHECK(worst_error(box, view, identity, DRR_METHOD_TRILINEAR) < (step == 0.0 ? 1e-2 : 1e-3));
    }
}

TEST_CASE("Stiff render: rays along voxel faces (pixels on voxel boundaries) leave no defect lines") {
    // A distant source (nearly parallel rays along z) and 41 x 41 pixels of one voxel's pitch at
    // the isocentre, centred at even mm there: on voxel faces. Every ray runs within a hair of an
    // x face and a y face through the whole volume.
    drr_view view;
    REQUIRE(drr_view_from_gantry(9.0e5, 9.0e5 + 100.0, 0.0, 41, 41, spacing * (9.0e5 + 100.0) / 9.0e5, &view) ==
            DRR_OK);
    Box box(view);
    const drr_pose identity = {0, 0, 0, 0, 0, 0};
    CHECK(worst_error(box, view, identity, DRR_METHOD_SIDDON) < 1e-6);
    // Rays along z with the step equal to the spacing: each face's ramp has its two kinks one
    // step apart, at the same place in their steps, so the midpoint rule's errors at them cancel;
    // what is left is float rounding.
    CHECK(worst_error(box, view, identity, DRR_METHOD_TRILINEAR) < 1e-6);
    // Inside the box's faces (pixels 14..26: x and y within +-12 mm) every ray is 32 mm of mu:
    // the image is flat there, to float rounding, for both methods (a defect line would be a row
    // or column off by a voxel's worth).
    for (int32_t method : {DRR_METHOD_SIDDON, DRR_METHOD_TRILINEAR}) {
        CAPTURE(method);
        std::vector<float> image(41 * 41);
        REQUIRE(drr_render(box.mem.ctx, 0, method, &identity, image.data(), image.size()) == DRR_OK);
        float lo = 1e30f, hi = 0.0f;
        for (int b = 14; b <= 26; ++b)
            for (int a = 14; a <= 26; ++a) {
                lo = std::min(lo, image[std::size_t(b) * 41 + a]);
                hi = std::max(hi, image[std::size_t(b) * 41 + a]);
            }
        CHECK(lo > 0.0f);
        CHECK((hi - lo) / hi < (method == DRR_METHOD_SIDDON ? 1e-5 : 1e-3));
    }
}

TEST_CASE("Stiff render: a CT moved out of every ray gives an image of exact zeros") {
    drr_view view;
    REQUIRE(drr_view_from_gantry(1000.0, 1500.0, 0.0, 16, 16, 2.0, &view) == DRR_OK);
    Box box(view);
    for (const drr_pose &pose : {drr_pose{0, 0, 0, 5.0e5, 0, 0}, drr_pose{10, -20, 30, 0, -9.0e5, 0}}) {
        for (int32_t method : {DRR_METHOD_SIDDON, DRR_METHOD_TRILINEAR}) {
            std::vector<float> image(16 * 16, -1.0f);
            REQUIRE(drr_render(box.mem.ctx, 0, method, &pose, image.data(), image.size()) == DRR_OK);
            for (float x : image) CHECK(x == 0.0f);
        }
    }
}
