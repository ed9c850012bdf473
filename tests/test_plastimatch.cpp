// SPDX-License-Identifier: Apache-2.0
// Plastimatch as the renderer of the registration benchmarks' radiographs
// (host_tools/bench/plastimatch_moved.hpp): the scene's views as its options, the pose as the
// transform its convert --xf applies, the CT as the grid it reads; and, where Plastimatch is
// installed, its radiograph of the CT it moved against this library's DRR at the pose.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "bench/plastimatch_moved.hpp"
#include "common/pose_error.hpp"
#include "common/session.hpp"
#include "io/metaimage.hpp"
#include "temp_dir.hpp"

namespace {

using drr::bench::Point3;
using drr::test::TempDir;

drr_view gantry(double degrees, int cols = 256, int rows = 256, double pixel_mm = 400.0 / 256.0) {
    drr_view view;
    REQUIRE(drr_view_from_gantry(1000.0, 1500.0, degrees, cols, rows, pixel_mm, &view) == DRR_OK);
    return view;
}

double largest_difference(const double *a, const double *b) {
    double d = 0.0;
    for (int i = 0; i < 3; ++i) d = std::max(d, std::abs(a[i] - b[i]));
    return d;
}

// A CT of `dims` voxels of `spacing` mm whose HU tell every voxel apart (so a permutation that
// puts one voxel in another's place shows), with the room's axes.
drr::tools::CtInput numbered_ct(const TempDir &dir, std::array<int, 3> dims, std::array<double, 3> spacing) {
    drr::ct::Volume v;
    v.dims = dims;
    v.spacing_mm = spacing;
    v.origin_mm = {-20.0, 10.0, 5.0};
    v.kind = drr::ct::VoxelKind::i16;
    for (std::size_t n = 0; n < v.voxel_count(); ++n) v.i16.push_back(int16_t(-1000 + 7 * int(n)));
    drr::io::write_metaimage(dir.file("numbered.mha"), v, false);
    drr::tools::CtRequest request;
    request.path = dir.file("numbered.mha");
    return drr::tools::load_ct(request);
}

}  // namespace

TEST_CASE("Plastimatch peer: a gantry view is its source angle 90 - gantry, and comes back as the same view") {
    const Point3 iso{3.0, -7.0, 11.0};
    for (double g : {-45.0, 0.0, 30.0, 45.0, 90.0, 180.0}) {
        CAPTURE(g);
        const drr_view view = gantry(g, 256, 192);
        const drr::bench::PeerView peer = drr::bench::peer_view(view, iso);
        CHECK(std::abs(std::remainder(peer.angle_deg - (90.0 - g), 360.0)) < 1e-9);
        CHECK(peer.geometry.sad_mm == doctest::Approx(1000.0));
        CHECK(peer.geometry.sid_mm == doctest::Approx(1500.0));
        CHECK(peer.geometry.detector_mm[0] == doctest::Approx(400.0));
        CHECK(peer.geometry.detector_mm[1] == doctest::Approx(300.0));
        CHECK(peer.geometry.isocenter_mm[2] == 11.0);
        // Through Plastimatch's own geometry (plastimatch_view, which drr-bench checks against its
        // images) and back into the room: every vector of the view.
        const drr_view back = drr::bench::room_view(peer);
        CHECK(largest_difference(back.source_mm, view.source_mm) < 1e-9);
        CHECK(largest_difference(back.detector_center_mm, view.detector_center_mm) < 1e-9);
        CHECK(largest_difference(back.detector_u, view.detector_u) < 1e-12);
        CHECK(largest_difference(back.detector_v, view.detector_v) < 1e-12);
        CHECK(back.pixel_mm[0] == doctest::Approx(view.pixel_mm[0]));
        CHECK(back.pixel_mm[1] == doctest::Approx(view.pixel_mm[1]));
        CHECK(back.cols == view.cols);
        CHECK(back.rows == view.rows);
    }
}

TEST_CASE("Plastimatch peer: views its options cannot give are refused, saying why") {
    const Point3 iso{0, 0, 0};
    drr_view tilted = gantry(30.0);
    tilted.source_mm[1] = 50.0;  // off the plane normal to the gantry axis
    CHECK_THROWS_WITH_AS(drr::bench::peer_view(tilted, iso), doctest::Contains("about the gantry axis only"),
                         std::invalid_argument);
    drr_view shifted = gantry(30.0);
    shifted.detector_center_mm[1] += 5.0;
    CHECK_THROWS_WITH_AS(drr::bench::peer_view(shifted, iso), doctest::Contains("central ray"), std::invalid_argument);
    drr_view turned = gantry(30.0);
    for (double &u : turned.detector_u) u = -u;
    CHECK_THROWS_WITH_AS(drr::bench::peer_view(turned, iso), doctest::Contains("rows run along the gantry axis"),
                         std::invalid_argument);
}

TEST_CASE("Plastimatch peer: the transform makes the moved CT at the identity the CT at the pose") {
    const Point3 c{12.0, -30.0, 7.5};  // the isocentre, CT frame
    const drr::ct::Matrix3 s = drr::bench::peer_to_room();
    const auto to_peer = [&](const Point3 &x) {  // S^T x
        return Point3{s[0] * x[0] + s[3] * x[1] + s[6] * x[2], s[1] * x[0] + s[4] * x[1] + s[7] * x[2],
                      s[2] * x[0] + s[5] * x[1] + s[8] * x[2]};
    };
    const Point3 c_peer = to_peer(c);
    for (const drr_pose &pose : {drr_pose{0, 0, 0, 0, 0, 0}, drr_pose{4, -3, 6, 8, -5, 6}, drr_pose{-20, 15, 30, -40, 25, 10}}) {
        const drr::bench::PeerTransform xf = drr::bench::peer_transform(pose, c_peer);
        for (const Point3 &p : {Point3{0, 0, 0}, Point3{100, -50, 20}, Point3{-80, 60, -120}}) {
            // The moved CT's point q that lands where the pose puts p (identity: room = q - c)
            // must sample the CT at p.
            const Point3 room = drr::tools::pose_to_room(pose, p, c);
            const Point3 q = to_peer({room[0] + c[0], room[1] + c[1], room[2] + c[2]});
            Point3 sampled{};
            for (int i = 0; i < 3; ++i) {
                sampled[std::size_t(i)] = xf.center[std::size_t(i)] + xf.t[std::size_t(i)];
                for (int j = 0; j < 3; ++j)
                    sampled[std::size_t(i)] +=
                        xf.a[std::size_t(3 * i + j)] * (q[std::size_t(j)] - xf.center[std::size_t(j)]);
            }
            const Point3 p_peer = to_peer(p);
            for (int i = 0; i < 3; ++i) CHECK(sampled[std::size_t(i)] == doctest::Approx(p_peer[std::size_t(i)]).epsilon(1e-12));
        }
        // The file holds A row by row, then t, then the centre, every digit of each.
        std::istringstream text(drr::bench::itk_transform_text(xf));
        std::string line, word;
        std::getline(text, line);
        CHECK(line == "#Insight Transform File V1.0");
        std::getline(text, line);
        std::getline(text, line);
        CHECK(line == "Transform: AffineTransform_double_3_3");
        text >> word;
        CHECK(word == "Parameters:");
        for (int k = 0; k < 12; ++k) {
            double x = 0;
            text >> x;
            CHECK(x == (k < 9 ? xf.a[std::size_t(k)] : xf.t[std::size_t(k - 9)]));
        }
        text >> word;
        CHECK(word == "FixedParameters:");
        for (double expected : xf.center) {
            double x = 0;
            text >> x;
            CHECK(x == expected);
        }
    }
}

TEST_CASE("Plastimatch peer: the CT it reads holds every voxel's mu at the voxel's point") {
    TempDir dir("peer_ct");
    const drr::tools::CtInput ct = numbered_ct(dir, {3, 4, 5}, {1.0, 2.0, 3.0});
    const Point3 iso{-18.0, 14.0, 11.0};
    const drr::bench::PeerCt peer = drr::bench::peer_ct(ct, iso);
    const drr::ct::Matrix3 s = drr::bench::peer_to_room();
    // Patient frame of a head-first-supine patient: (x, y, z) = (room x, -room z, room y).
    CHECK(peer.mu.dims == std::array<int, 3>{3, 5, 4});
    CHECK(peer.mu.spacing_mm == std::array<double, 3>{1.0, 3.0, 2.0});
    CHECK(peer.isocenter == Point3{-18.0, -11.0, 14.0});
    for (int k = 0; k < 5; ++k)
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 3; ++i) {
                const Point3 x = ct.voxel_point({double(i), double(j), double(k)});
                const Point3 in_peer{s[0] * x[0] + s[3] * x[1] + s[6] * x[2], s[1] * x[0] + s[4] * x[1] + s[7] * x[2],
                                     s[2] * x[0] + s[5] * x[1] + s[8] * x[2]};
                std::size_t at = 0, stride = 1;
                for (int a = 0; a < 3; ++a) {
                    const double index = (in_peer[std::size_t(a)] - peer.mu.origin_mm[std::size_t(a)]) /
                                         peer.mu.spacing_mm[std::size_t(a)];
                    REQUIRE(std::abs(index - std::round(index)) < 1e-9);
                    REQUIRE(index > -0.5);
                    REQUIRE(index < peer.mu.dims[std::size_t(a)] - 0.5);
                    at += std::size_t(std::lround(index)) * stride;
                    stride *= std::size_t(peer.mu.dims[std::size_t(a)]);
                }
                const int hu = -1000 + 7 * (i + 3 * (j + 4 * k));
                CHECK(peer.mu.f32[at] == float(0.02 * std::max(0.0, 1.0 + hu / 1000.0)));
            }
    // Plastimatch ignores a direction: a CT whose voxel axes are turned is refused.
    drr::tools::CtInput turned = ct;
    const double c = std::cos(0.3), sn = std::sin(0.3);
    const double direction[9] = {c, -sn, 0, sn, c, 0, 0, 0, 1};
    std::copy(direction, direction + 9, turned.volume.direction);
    CHECK_THROWS_WITH_AS(drr::bench::peer_ct(turned, iso), doctest::Contains("ignores a CT's direction"),
                         std::invalid_argument);
}

TEST_CASE("Plastimatch peer: its radiograph of the CT it moved is this library's DRR at the pose") {
    if (!drr::bench::plastimatch_available()) {
        MESSAGE("plastimatch is not installed: skipped (toolchain/setup.sh --with-plastimatch)");
        return;
    }
    // A 64^3 CT at 4 mm: water with a bone block off the centre on every axis, so that any
    // wrong sign or axis of the pose moves its shadow.
    TempDir dir("peer_render");
    drr::ct::Volume v;
    v.dims = {64, 64, 64};
    v.spacing_mm = {4.0, 4.0, 4.0};
    v.origin_mm = {-126.0, -126.0, -126.0};
    v.kind = drr::ct::VoxelKind::i16;
    v.i16.assign(v.voxel_count(), -1000);
    for (int k = 8; k < 56; ++k)
        for (int j = 8; j < 56; ++j)
            for (int i = 8; i < 56; ++i) {
                const bool bone = i >= 36 && i < 48 && j >= 14 && j < 22 && k >= 30 && k < 50;
                v.i16[std::size_t(i + 64 * (j + 64 * k))] = bone ? 1000 : 0;
            }
    drr::io::write_metaimage(dir.file("ct.mha"), v, false);
    drr::tools::CtRequest request;
    request.path = dir.file("ct.mha");
    const drr::tools::CtInput ct = drr::tools::load_ct(request);
    const Point3 iso{2.0, -6.0, 2.0};  // a voxel centre: quarter turns about it map voxels onto voxels
    // Rows unlike columns, so that an exchange of the two shows.
    const std::vector<drr_view> views{gantry(-45.0, 64, 48, 400.0 / 64.0), gantry(45.0, 64, 48, 400.0 / 64.0)};
    drr::bench::PeerRenderer peer(ct, iso, views, dir.file("work"), 2);

    drr::tools::Session session(drr::tools::make_config(2, 2, 64, 48, DRR_FEATURE_SIDDON, 0.0));
    session.set_volume(ct.volume, iso.data());
    for (int k = 0; k < 2; ++k) session.set_view(k, views[std::size_t(k)]);
    // Relative RMS difference of Plastimatch's images to our Siddon at `at`, view k.
    const auto relative_rms = [&](const std::vector<std::vector<float>> &theirs, int k, const drr_pose &at) {
        std::vector<float> ours;
        session.render(k, DRR_METHOD_SIDDON, at, ours);
        REQUIRE(theirs[std::size_t(k)].size() == ours.size());
        double d = 0.0, n = 0.0;
        for (std::size_t i = 0; i < ours.size(); ++i) {
            d += (double(theirs[std::size_t(k)][i]) - ours[i]) * (double(theirs[std::size_t(k)][i]) - ours[i]);
            n += double(ours[i]) * ours[i];
        }
        return std::sqrt(d / n);
    };
    // Whole-voxel translations and quarter turns about each axis resample no voxel between
    // others: the two programs must then agree to float rounding, whatever the axis or sign.
    for (const drr_pose &exact : {drr_pose{0, 0, 0, 0, 0, 0}, drr_pose{0, 0, 0, 8, -4, 12}, drr_pose{90, 0, 0, 4, 0, 0},
                                  drr_pose{0, 90, 0, 0, -8, 0}, drr_pose{0, 0, -90, 0, 0, 4}}) {
        CAPTURE(exact.rx_deg);
        CAPTURE(exact.ry_deg);
        CAPTURE(exact.rz_deg);
        const std::vector<std::vector<float>> theirs = peer.render(exact);
        REQUIRE(theirs.size() == 2);
        for (int k = 0; k < 2; ++k) CHECK(relative_rms(theirs, k, exact) < 1e-5);
    }
    // A general pose: the block's edges are resampled (blurred) by the move; at the mirrored pose
    // (a sign error in the transform) the images differ many times more.
    const drr_pose pose{4.0, -3.0, 6.0, 8.0, -5.0, 6.0};
    const drr_pose mirrored{-4.0, 3.0, -6.0, -8.0, 5.0, -6.0};
    const std::vector<std::vector<float>> theirs = peer.render(pose);
    for (int k = 0; k < 2; ++k) {
        CAPTURE(k);
        const double at_pose = relative_rms(theirs, k, pose), at_mirror = relative_rms(theirs, k, mirrored);
        MESSAGE("view " << k << ": relative RMS difference " << at_pose << " at the pose, " << at_mirror
                        << " at the mirrored pose");
        CHECK(at_pose < 0.02);  // the resampling's blur of the block's edges
        CHECK(at_mirror > 5.0 * at_pose);
    }
}
