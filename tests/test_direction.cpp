// SPDX-License-Identifier: Apache-2.0
// A volume's direction (drr_volume.direction): voxel axes turned or mirrored in the CT frame give
// the line integrals of the CT where it lies, by closed form and by the same anatomy laid out
// along the CT axes; the identity written out is the identity.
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
using Vec = std::array<double, 3>;
using Mat = std::array<double, 9>;  // row-major, as drr_volume.direction

constexpr double pi = 3.14159265358979323846;

Vec operator+(const Vec &a, const Vec &b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec operator-(const Vec &a, const Vec &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec operator*(double k, const Vec &a) { return {k * a[0], k * a[1], k * a[2]}; }
double dot(const Vec &a, const Vec &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec column(const Mat &m, int c) { return {m[c], m[3 + c], m[6 + c]}; }
Vec times(const Mat &m, const Vec &x) {
    return {m[0] * x[0] + m[1] * x[1] + m[2] * x[2], m[3] * x[0] + m[4] * x[1] + m[5] * x[2],
            m[6] * x[0] + m[7] * x[1] + m[8] * x[2]};
}
Vec times_transpose(const Mat &m, const Vec &x) {
    return {dot(column(m, 0), x), dot(column(m, 1), x), dot(column(m, 2), x)};
}
Mat product(const Mat &a, const Mat &b) {
    Mat out{};
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k) out[3 * r + c] += a[3 * r + k] * b[3 * k + c];
    return out;
}

// Rotation by `deg` about the unit axis `n` (Rodrigues).
Mat rotation(const Vec &n, double deg) {
    const double c = std::cos(deg * pi / 180.0), s = std::sin(deg * pi / 180.0), t = 1.0 - c;
    return {t * n[0] * n[0] + c,        t * n[0] * n[1] - s * n[2], t * n[0] * n[2] + s * n[1],
            t * n[0] * n[1] + s * n[2], t * n[1] * n[1] + c,        t * n[1] * n[2] - s * n[0],
            t * n[0] * n[2] - s * n[1], t * n[1] * n[2] + s * n[0], t * n[2] * n[2] + c};
}
Vec unit(const Vec &v) { return (1.0 / std::sqrt(dot(v, v))) * v; }

// The pose's room-to-CT map of DESIGN.md: x_ct = R^T (x_room - t) + c, R = Rz Ry Rx.
Vec room_to_ct(const drr_pose &p, const Vec &isocenter, const Vec &x_room) {
    const Mat r =
        product(rotation({0, 0, 1}, p.rz_deg), product(rotation({0, 1, 0}, p.ry_deg), rotation({1, 0, 0}, p.rx_deg)));
    return times_transpose(r, x_room - Vec{p.tx_mm, p.ty_mm, p.tz_mm}) + isocenter;
}

Vec pixel_centre(const drr_view &v, int a, int b) {
    const double da = (a - 0.5 * (v.cols - 1)) * v.pixel_mm[0], db = (b - 0.5 * (v.rows - 1)) * v.pixel_mm[1];
    return Vec{v.detector_center_mm[0], v.detector_center_mm[1], v.detector_center_mm[2]} +
           da * Vec{v.detector_u[0], v.detector_u[1], v.detector_u[2]} +
           db * Vec{v.detector_v[0], v.detector_v[1], v.detector_v[2]};
}

// Length of the segment p0 -> p1 inside the box of centre `centre`, unit axes the columns of
// `axes` and half sizes `half` (Kay and Kajiya's slabs, one pair per box axis).
double chord_in_box(const Vec &p0, const Vec &p1, const Vec &centre, const Mat &axes, const Vec &half) {
    double t0 = 0.0, t1 = 1.0;
    for (int a = 0; a < 3; ++a) {
        const Vec e = column(axes, a);
        const double start = dot(p0 - centre, e), run = dot(p1 - p0, e);
        if (run == 0.0) {
            if (std::abs(start) > half[a]) return 0.0;
            continue;
        }
        double ta = (-half[a] - start) / run, tb = (half[a] - start) / run;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    return t1 > t0 ? (t1 - t0) * std::sqrt(dot(p1 - p0, p1 - p0)) : 0.0;
}

struct Context {
    ContextMemory mem;
    explicit Context(uint32_t features, int cols = 40, int rows = 32) : mem(make_config(1, 1, cols, rows, features)) {}
    std::vector<float> render(const drr_volume &volume, const Vec &iso, const drr_view &view, int32_t method,
                              const drr_pose &pose) {
        REQUIRE(drr_set_volume(mem.ctx, &volume, iso.data()) == DRR_OK);
        REQUIRE(drr_set_view(mem.ctx, 0, &view) == DRR_OK);
        std::vector<float> image(std::size_t(view.cols) * std::size_t(view.rows));
        REQUIRE(drr_render(mem.ctx, 0, method, &pose, image.data(), image.size()) == DRR_OK);
        return image;
    }
};

drr_view gantry(double deg, int cols = 40, int rows = 32, double pitch = 4.0) {
    drr_view view;
    REQUIRE(drr_view_from_gantry(600.0, 900.0, deg, cols, rows, pitch, &view) == DRR_OK);
    return view;
}

double largest_difference(const std::vector<float> &a, const std::vector<float> &b) {
    double worst = 0.0;
    for (std::size_t p = 0; p < a.size(); ++p) worst = std::max(worst, std::abs(double(a[p]) - double(b[p])));
    return worst;
}

// A volume of these voxels, their axes turned by `direction` (row-major; nullptr: the identity).
drr_volume volume_of(const int dims[3], const double spacing[3], const double origin[3], int32_t type,
                     const void *voxels, const double *direction) {
    drr_volume v;
    std::memset(&v, 0, sizeof v);
    v.struct_size = sizeof v;
    for (int a = 0; a < 3; ++a) {
        v.dims[a] = dims[a];
        v.spacing_mm[a] = spacing[a];
        v.origin_mm[a] = origin[a];
    }
    if (direction != nullptr) std::copy(direction, direction + 9, v.direction);
    v.voxel_type = type;
    v.voxels = voxels;
    return v;
}

// A float mu volume holding one block; voxel axes turned (or mirrored) by `direction`.
struct TurnedBlock {
    std::array<int, 3> dims{20, 16, 12};
    std::array<double, 3> spacing{2.0, 1.5, 2.5};
    std::array<int, 3> lo{4, 3, 2}, hi{15, 12, 9};
    float mu = 0.02f;
    Mat direction;
    Vec origin;
    std::vector<float> voxels;

    explicit TurnedBlock(const Mat &d) : direction(d) {
        voxels.assign(std::size_t(dims[0]) * dims[1] * dims[2], 0.0f);
        for (int k = lo[2]; k <= hi[2]; ++k)
            for (int j = lo[1]; j <= hi[1]; ++j)
                for (int i = lo[0]; i <= hi[0]; ++i) voxels[(std::size_t(k) * dims[1] + j) * dims[0] + i] = mu;
        // The volume centred on (3, -2, 5) of the CT frame, whichever way its axes point.
        Vec half_extent;
        for (int a = 0; a < 3; ++a) half_extent[a] = 0.5 * (dims[a] - 1) * spacing[a];
        origin = Vec{3, -2, 5} - times(direction, half_extent);
    }
    drr_volume volume() const {
        return volume_of(dims.data(), spacing.data(), origin.data(), DRR_VOXEL_F32_MU, voxels.data(), direction.data());
    }
    // The block in the CT frame: centre, axes and half sizes from the voxel faces.
    Vec centre() const {
        Vec g;
        for (int a = 0; a < 3; ++a) g[a] = 0.5 * (lo[a] + hi[a]) * spacing[a];
        return origin + times(direction, g);
    }
    Vec half() const {
        Vec h;
        for (int a = 0; a < 3; ++a) h[a] = 0.5 * (hi[a] - lo[a] + 1) * spacing[a];
        return h;
    }
};

TEST_CASE("A turned or mirrored volume gives the closed-form line integrals of its block where it lies" *
          needs(DRR_FEATURE_SIDDON)) {
    const Mat oblique = rotation(unit({1, 2, 2}), 35.0);
    Mat mirrored = oblique;
    for (int r = 0; r < 3; ++r) mirrored[3 * r + 1] = -mirrored[3 * r + 1];  // e_j flipped: det -1
    const Mat quarter_turn = {0, 0, 1, 1, 0, 0, 0, 1, 0};                    // i -> y, j -> z, k -> x
    const drr_pose poses[] = {{0, 0, 0, 0, 0, 0}, {3.0, -2.0, 4.0, 2.0, -3.0, 1.0}};
    const Vec iso{1.0, 0.5, -1.0};
    Context ctx(DRR_FEATURE_SIDDON);
    int pixels_hit = 0;
    for (const Mat &direction : {oblique, mirrored, quarter_turn}) {
        const TurnedBlock block(direction);
        for (double g : {0.0, 90.0, 215.0}) {
            const drr_view view = gantry(g);
            for (const drr_pose &pose : poses) {
                const std::vector<float> image = ctx.render(block.volume(), iso, view, DRR_METHOD_SIDDON, pose);
                const Vec source = room_to_ct(pose, iso, {view.source_mm[0], view.source_mm[1], view.source_mm[2]});
                for (int b = 0; b < view.rows; ++b)
                    for (int a = 0; a < view.cols; ++a) {
                        const Vec pixel = room_to_ct(pose, iso, pixel_centre(view, a, b));
                        const double expected =
                            double(block.mu) * chord_in_box(source, pixel, block.centre(), direction, block.half());
                        const float got = image[std::size_t(b) * view.cols + a];
                        pixels_hit += expected > 0.0;
                        REQUIRE_MESSAGE(std::abs(double(got) - expected) <= 1e-5 * (1.0 + expected), "gantry ", g,
                                        " pixel (", a, ", ", b, "): ", got, " vs ", expected);
                    }
            }
        }
    }
    CHECK(pixels_hit > 1000);  // the block's shadow is on the detector, not beside it
}

// The same anatomy twice: as `voxels` along the CT axes, and with its voxel axes permuted (and
// one reversed) so that i, j, k of the copy run along z, -x and y of the CT frame.
struct PermutedCopy {
    static constexpr int n[3] = {18, 14, 10};  // along x, y, z
    static constexpr double s[3] = {2.0, 2.5, 3.0};
    std::vector<int16_t> plain, permuted;
    drr_volume plain_volume, permuted_volume;

    PermutedCopy() {
        plain.resize(std::size_t(n[0]) * n[1] * n[2]);
        for (int z = 0; z < n[2]; ++z)
            for (int y = 0; y < n[1]; ++y)
                for (int x = 0; x < n[0]; ++x) {
                    const double dx = (x - 8.5) / 8.0, dy = (y - 6.5) / 6.0, dz = (z - 4.5) / 4.5;
                    const bool inside = dx * dx + dy * dy + dz * dz < 1.0;
                    const int bone = x > 11 && y < 5 ? 900 : 0;  // off-centre: shows any flip
                    plain[(std::size_t(z) * n[1] + y) * n[0] + x] =
                        int16_t(inside ? 30 + bone + (x * 7 + y * 13 + z * 3) % 50 : -1000);
                }
        // Copy voxel (i, j, k) is plain voxel (x, y, z) = (n0 - 1 - j, k, i).
        const int m[3] = {n[2], n[0], n[1]};
        permuted.resize(plain.size());
        for (int k = 0; k < m[2]; ++k)
            for (int j = 0; j < m[1]; ++j)
                for (int i = 0; i < m[0]; ++i)
                    permuted[(std::size_t(k) * m[1] + j) * m[0] + i] =
                        plain[(std::size_t(i) * n[1] + k) * n[0] + (n[0] - 1 - j)];
        const double plain_origin[3] = {-17.0, -16.25, -13.5};  // centred on the CT origin
        plain_volume = volume_of(n, s, plain_origin, DRR_VOXEL_I16_HU, plain.data(), nullptr);
        const int dims[3] = {m[0], m[1], m[2]};
        const double spacing[3] = {s[2], s[0], s[1]};
        // Its voxel (0, 0, 0) is the plain one at (n0 - 1, 0, 0); e_i = z, e_j = -x, e_k = y.
        const double origin[3] = {-17.0 + (n[0] - 1) * s[0], -16.25, -13.5};
        const double direction[9] = {0, -1, 0, 0, 0, 1, 1, 0, 0};
        permuted_volume = volume_of(dims, spacing, origin, DRR_VOXEL_I16_HU, permuted.data(), direction);
    }
};

TEST_CASE("A CT with permuted voxel axes and the matching direction gives the DRR of the same CT laid along the axes" *
          needs_a_ray_caster()) {
    PermutedCopy ct;
    const Vec iso{0.5, -1.0, 1.5};
    const drr_pose pose{2.0, -1.5, 3.0, 1.0, 2.0, -1.5};
    for (int32_t method : ray_cast_methods()) {
        Context ctx(drr_compiled_features() & (DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR));
        for (double g : {0.0, 90.0, 300.0}) {
            const drr_view view = gantry(g, 40, 32, 2.0);
            const std::vector<float> plain = ctx.render(ct.plain_volume, iso, view, method, pose);
            const std::vector<float> turned = ctx.render(ct.permuted_volume, iso, view, method, pose);
            const double peak = double(*std::max_element(plain.begin(), plain.end()));
            CHECK(peak > 0.3);
            // The same samples of the same voxels: they differ only in the rounding of the order.
            CHECK_MESSAGE(largest_difference(plain, turned) <= 1e-5 * peak, "method ", method, " gantry ", g);
        }
    }
}

TEST_CASE("A light slab of a CT with permuted voxel axes gives the images of the CT laid along the axes" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    using namespace drr::test::lightfield;
    PermutedCopy ct;
    drr_view view;
    REQUIRE(drr_view_from_gantry(sad_mm, sid_mm, 30.0, detector_cols, detector_rows, pitch_mm, &view) == DRR_OK);
    const drr_config cfg = make_config(1, 1, max_side, max_side, lightfield_features);
    std::vector<float> images[2];
    std::uint64_t fingerprints[2];
    const drr_volume volumes[2] = {ct.plain_volume, ct.permuted_volume};
    for (int c = 0; c < 2; ++c) {
        ContextMemory mem(cfg);
        REQUIRE(drr_set_volume(mem.ctx, &volumes[c], origin_point()) == DRR_OK);
        REQUIRE(drr_set_view(mem.ctx, 0, &view) == DRR_OK);
        REQUIRE(drr_ct_fingerprint(mem.ctx, &fingerprints[c]) == DRR_OK);
        drr_slab_info info;
        REQUIRE(drr_slab_plan(mem.ctx, 0, &search_space, focal_mm, image_mm, DRR_SLAB_F32, &info) == DRR_OK);
        const std::vector<float> samples = render_slices(mem.ctx, info);
        const Slab slab = make_slab(info, samples.data(), samples.size() * sizeof(float));
        REQUIRE(drr_attach_slab(mem.ctx, 0, slab.blob.data(), slab.blob.size()) == DRR_OK);
        images[c].assign(std::size_t(view.cols) * std::size_t(view.rows), 0.0f);
        REQUIRE(drr_render(mem.ctx, 0, DRR_METHOD_LIGHTFIELD, &inside_poses[0], images[c].data(), images[c].size()) ==
                DRR_OK);
    }
    CHECK(fingerprints[0] != fingerprints[1]);  // a slab of one is refused by the other
    const double peak = double(*std::max_element(images[0].begin(), images[0].end()));
    CHECK(peak > 0.3);
    // Slab planes are planned from the CT-frame box of the tissue: the same box for both.
    CHECK(largest_difference(images[0], images[1]) <= 1e-5 * peak);
}

TEST_CASE("The identity written out is the all-zero direction, bit for bit and fingerprint for fingerprint" *
          needs_a_ray_caster()) {
    std::vector<int16_t> voxels = textured_phantom(16);
    drr_volume zero = describe_volume(16, 2.0, DRR_VOXEL_I16_HU, voxels.data());
    drr_volume identity = zero;
    const double eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    std::copy(eye, eye + 9, identity.direction);
    drr_volume turned = zero;
    const Mat r = rotation(unit({0, 0, 1}), 10.0);
    std::copy(r.begin(), r.end(), turned.direction);
    const drr_pose pose{1.0, 2.0, -1.0, 0.5, 0.0, -0.5};
    const drr_view view = gantry(40.0, 24, 20, 2.0);
    for (int32_t method : ray_cast_methods()) {
        Context ctx(ray_cast_features(), 24, 20);
        const std::vector<float> a = ctx.render(zero, {0, 0, 0}, view, method, pose);
        const std::vector<float> b = ctx.render(identity, {0, 0, 0}, view, method, pose);
        const std::vector<float> c = ctx.render(turned, {0, 0, 0}, view, method, pose);
        CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
        CHECK(largest_difference(a, c) > 0.1);  // a turned CT is another image
    }
    if (compiled(DRR_FEATURE_LIGHTFIELD | DRR_FEATURE_SIDDON)) {
        ContextMemory mem(make_config(1, 1, 8, 8, DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD));
        std::uint64_t f[3];
        const drr_volume *volumes[3] = {&zero, &identity, &turned};
        for (int v = 0; v < 3; ++v) {
            REQUIRE(drr_set_volume(mem.ctx, volumes[v], origin_point()) == DRR_OK);
            REQUIRE(drr_ct_fingerprint(mem.ctx, &f[v]) == DRR_OK);
        }
        CHECK(f[0] == f[1]);
        CHECK(f[0] != f[2]);
    }
}

}  // namespace
