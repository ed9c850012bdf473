// SPDX-License-Identifier: Apache-2.0
// Light-field rendering through drr.h alone: slabs built as drr-slab builds them, attached
// borrowed or loaded in chunks, rendered against Siddon and against each other (threads, value
// types, a bytewise copy of the context); coverage of the search space, slabs detached by a new
// CT, isocentre or view, and calls out of order or outside the configuration.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <vector>

#include "slab_support.hpp"

using namespace drr::test;
using namespace drr::test::lightfield;

TEST_CASE("Light field: at the identity pose each pixel is its slab sample, inside the search space close to Siddon" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    for (double gantry : {0.0, 30.0}) {
        CAPTURE(gantry);
        Setup setup;
        setup.gantry_deg = gantry;
        Scene scene(setup);
        const Slab slab = build_slab(scene);
        const drr_slab_info &info = slab.info;
        REQUIRE(drr_attach_slab(scene.ctx(), 0, slab.blob.data(), slab.blob.size()) == DRR_OK);

        // The identity pose's source is focal sample u = v = 0; its pixels lie on the image lattice
        // that pixel (0, 0) anchors, one image sample per pixel.
        const std::vector<float> image = scene.render(DRR_METHOD_LIGHTFIELD, identity);
        const int iu = sample_at(info.u, 0.0), iv = sample_at(info.v, 0.0);
        const std::array<double, 2> anchor = identity_pixel_on_image_plane(info, 0, 0);
        const int s0 = sample_at(info.s, anchor[0]), t0 = sample_at(info.t, anchor[1]);
        const float *slice = slab.samples() + (std::size_t(iu) * std::size_t(info.v.count) + std::size_t(iv)) *
                                                  slice_samples(info);
        for (int b = 0; b < scene.view.rows; ++b)
            for (int a = 0; a < scene.view.cols; ++a) {
                const std::size_t sample = std::size_t(t0 + b) * std::size_t(info.s.count) + std::size_t(s0 + a);
                REQUIRE(image[std::size_t(b) * std::size_t(scene.view.cols) + std::size_t(a)] == slice[sample]);
            }
        // The slab's whole lines hold the same chords as Siddon's source-to-pixel segments.
        const std::vector<float> exact = scene.render(DRR_METHOD_SIDDON, identity);
        const double top = largest(exact);
        CHECK(top > 0.5);  // a real image: rays cross some 40 mm of water-like tissue (0.02 per mm) and bone
        for (std::size_t p = 0; p < image.size(); ++p) REQUIRE(std::abs(image[p] - exact[p]) <= 1e-5 * top);

        // Off the lattice, quadrilinear interpolation blurs what varies within a sample: this
        // phantom's texture changes from voxel to voxel (2 mm, the image sampling) and its bone and
        // lung have sharp edges. Measured: RMSE 0.8 to 1.6 % of the image maximum, where shifting
        // the pose by one image sample changes Siddon's image by 5.4 to 6.6 %. So the bound: an
        // RMSE under a third of what a one-sample misplacement costs (a light field that maps rays
        // one sample off fails it), and under 2.5 % of the maximum.
        for (const drr_pose &pose : inside_poses) {
            CAPTURE(pose.rx_deg);
            const std::vector<float> light = scene.render(DRR_METHOD_LIGHTFIELD, pose);
            const std::vector<float> siddon = scene.render(DRR_METHOD_SIDDON, pose);
            drr_pose moved = pose;
            moved.tx_mm += image_mm;
            const double one_sample_off = rmse(siddon, scene.render(DRR_METHOD_SIDDON, moved));
            const double error = rmse(light, siddon);
            CHECK(error < one_sample_off / 3.0);
            CHECK(error < 0.025 * largest(siddon));
        }
    }
}

TEST_CASE("Light field: slabs and images are bitwise the same for 1 and 3 threads" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    Setup one_thread, three_threads;
    one_thread.threads = 1;
    three_threads.threads = 3;
    Scene one(one_thread), three(three_threads);
    const Slab built_by_one = build_slab(one), built_by_three = build_slab(three);
    REQUIRE(built_by_one.blob.size() == built_by_three.blob.size());
    CHECK(std::memcmp(built_by_one.blob.data(), built_by_three.blob.data(), built_by_one.blob.size()) == 0);

    REQUIRE(drr_attach_slab(one.ctx(), 0, built_by_one.blob.data(), built_by_one.blob.size()) == DRR_OK);
    REQUIRE(drr_attach_slab(three.ctx(), 0, built_by_one.blob.data(), built_by_one.blob.size()) == DRR_OK);
    CHECK(same_floats(one.render(DRR_METHOD_LIGHTFIELD, identity), three.render(DRR_METHOD_LIGHTFIELD, identity)));
    for (const drr_pose &pose : inside_poses)
        CHECK(same_floats(one.render(DRR_METHOD_LIGHTFIELD, pose), three.render(DRR_METHOD_LIGHTFIELD, pose)));
}

TEST_CASE("Light-field calls out of order or outside the configuration" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    Scene scene;
    const std::size_t pixels = scene.pixels();
    expect_render_refused(scene.ctx(), 0, DRR_METHOD_LIGHTFIELD, identity, pixels, DRR_ERR_STATE, "no slab yet");
    const Slab slab = build_slab(scene);
    const Blob &blob = slab.blob;

    SUBCASE("a light-field render checks its buffer and pose as any render does") {
        REQUIRE(drr_attach_slab(scene.ctx(), 0, blob.data(), blob.size()) == DRR_OK);
        expect_render_refused(scene.ctx(), 0, DRR_METHOD_LIGHTFIELD, identity, pixels - 1, DRR_ERR_MEMORY,
                              "image one pixel short");
        drr_pose nan_pose = identity;
        nan_pose.tz_mm = std::nan("");
        expect_render_refused(scene.ctx(), 0, DRR_METHOD_LIGHTFIELD, nan_pose, pixels, DRR_ERR_NOT_FINITE, "NaN pose");
        expect_render_refused(scene.ctx(), 1, DRR_METHOD_LIGHTFIELD, identity, pixels, DRR_ERR_CAPACITY, "view 1");
    }

    SUBCASE("without DRR_FEATURE_LIGHTFIELD every light-field call is unsupported") {
        Setup setup;
        setup.features = DRR_FEATURE_SIDDON;
        Scene plain(setup);
        drr_context *ctx = plain.ctx();
        CHECK(drr_attach_slab(ctx, 0, blob.data(), blob.size()) == DRR_ERR_UNSUPPORTED);
        expect_render_refused(ctx, 0, DRR_METHOD_LIGHTFIELD, identity, pixels, DRR_ERR_UNSUPPORTED,
                              "light field not configured");
        drr_slab_info info;
        CHECK(drr_slab_plan(ctx, 0, &search_space, focal_mm, image_mm, DRR_SLAB_F32, &info) == DRR_ERR_UNSUPPORTED);
        std::vector<float> slice(slice_samples(slab.info), sentinel);
        CHECK(drr_slab_render_slice(ctx, &slab.info, 0, 0, slice.data(), slice.size()) == DRR_ERR_UNSUPPORTED);
        CHECK(std::all_of(slice.begin(), slice.end(), [](float x) { return x == sentinel; }));
        uint64_t fingerprint = 0;
        CHECK(drr_ct_fingerprint(ctx, &fingerprint) == DRR_ERR_UNSUPPORTED);
        CHECK(drr_slab_load_begin(ctx, 0, blob.size()) == DRR_ERR_UNSUPPORTED);
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data(), 1) == DRR_ERR_UNSUPPORTED);
        CHECK(drr_slab_load_end(ctx, 0) == DRR_ERR_UNSUPPORTED);
        CHECK(drr_detach_slab(ctx, 0) == DRR_ERR_UNSUPPORTED);
        // The same scene without the light field still renders Siddon.
        CHECK(same_floats(plain.render(DRR_METHOD_SIDDON, identity), scene.render(DRR_METHOD_SIDDON, identity)));

        drr_config cfg = make_config(1, 1, 8, 8, DRR_FEATURE_SIDDON);
        cfg.slab_buffer_bytes = blob.size();
        CHECK(drr_context_size(&cfg) == 0);
        Blob memory(1 << 16);
        drr_context *none = nullptr;
        CHECK(drr_context_init(memory.data(), memory.size(), &cfg, &none) == DRR_ERR_ARGUMENT);
        CHECK(none == nullptr);
        cfg.features |= DRR_FEATURE_LIGHTFIELD;
        CHECK(drr_context_size(&cfg) > blob.size());
    }
    SUBCASE("slabs need a volume and the view") {
        drr_config cfg = make_config(1, 2, max_side, max_side, lightfield_features);
        cfg.slab_buffer_bytes = blob.size();  // so that a load is refused for its order alone
        ContextMemory fresh(cfg);
        drr_slab_info info;
        uint64_t fingerprint = 0;
        std::vector<float> slice(slice_samples(slab.info), sentinel);
        CHECK(drr_attach_slab(fresh.ctx, 0, blob.data(), blob.size()) == DRR_ERR_STATE);
        CHECK(drr_ct_fingerprint(fresh.ctx, &fingerprint) == DRR_ERR_STATE);
        CHECK(drr_slab_plan(fresh.ctx, 0, &search_space, focal_mm, image_mm, DRR_SLAB_F32, &info) == DRR_ERR_STATE);
        expect_refused(fresh, DRR_ERR_STATE, "load before a volume",
                       [&] { return drr_slab_load_begin(fresh.ctx, 0, blob.size()); });
        expect_refused(fresh, DRR_ERR_STATE, "slice before a volume",
                       [&] { return drr_slab_render_slice(fresh.ctx, &slab.info, 0, 0, slice.data(), slice.size()); });
        CHECK(std::all_of(slice.begin(), slice.end(), [](float x) { return x == sentinel; }));
        REQUIRE(drr_set_volume(fresh.ctx, &scene.volume, scene.setup.isocenter) == DRR_OK);
        CHECK(drr_attach_slab(fresh.ctx, 0, blob.data(), blob.size()) == DRR_ERR_STATE);
        CHECK(drr_slab_plan(fresh.ctx, 0, &search_space, focal_mm, image_mm, DRR_SLAB_F32, &info) == DRR_ERR_STATE);
        expect_refused(fresh, DRR_ERR_STATE, "load before the view",
                       [&] { return drr_slab_load_begin(fresh.ctx, 0, blob.size()); });
        REQUIRE(drr_set_view(fresh.ctx, 1, &scene.view) == DRR_OK);
        CHECK(drr_attach_slab(fresh.ctx, 0, blob.data(), blob.size()) == DRR_ERR_STATE);
        expect_refused(fresh, DRR_ERR_STATE, "load of view 0, only view 1 set",
                       [&] { return drr_slab_load_begin(fresh.ctx, 0, blob.size()); });
        CHECK(drr_attach_slab(fresh.ctx, 1, blob.data(), blob.size()) == DRR_OK);
        CHECK(drr_slab_load_begin(fresh.ctx, 1, blob.size()) == DRR_OK);
    }
    SUBCASE("loading needs a slab buffer in the configuration") {
        CHECK(drr_slab_load_begin(scene.ctx(), 0, blob.size()) == DRR_ERR_UNSUPPORTED);
        CHECK(drr_slab_load_begin(scene.ctx(), 0, 1) == DRR_ERR_UNSUPPORTED);
    }
    SUBCASE("chunked loading: sizes and order") {
        Setup setup;
        setup.slab_buffer_bytes = blob.size();
        Scene loader(setup);
        drr_context *ctx = loader.ctx();
        const std::vector<float> borrowed = [&] {
            REQUIRE(drr_attach_slab(scene.ctx(), 0, blob.data(), blob.size()) == DRR_OK);
            return scene.render(DRR_METHOD_LIGHTFIELD, identity);
        }();

        CHECK(drr_slab_load_chunk(ctx, 0, blob.data(), 1) == DRR_ERR_STATE);
        CHECK(drr_slab_load_end(ctx, 0) == DRR_ERR_STATE);
        CHECK(drr_slab_load_begin(ctx, 0, blob.size() + 1) == DRR_ERR_CAPACITY);
        CHECK(drr_slab_load_begin(ctx, 0, 0) == DRR_ERR_ARGUMENT);
        CHECK(drr_slab_load_begin(ctx, 1, blob.size()) == DRR_ERR_CAPACITY);  // view index

        // A chunk past the announced size is refused and changes nothing: the load goes on.
        REQUIRE(drr_slab_load_begin(ctx, 0, blob.size()) == DRR_OK);
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data(), blob.size() - 10) == DRR_OK);
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data() + blob.size() - 10, 11) == DRR_ERR_CAPACITY);
        CHECK(drr_slab_load_chunk(ctx, 0, nullptr, 10) == DRR_ERR_ARGUMENT);
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data() + blob.size() - 10, 0) == DRR_OK);
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data() + blob.size() - 10, 10) == DRR_OK);
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data(), 1) == DRR_ERR_CAPACITY);
        REQUIRE(drr_slab_load_end(ctx, 0) == DRR_OK);
        CHECK(same_floats(loader.render(DRR_METHOD_LIGHTFIELD, identity), borrowed));
        // A begin refused for its size leaves the loaded slab attached.
        CHECK(drr_slab_load_begin(ctx, 0, blob.size() + 1) == DRR_ERR_CAPACITY);
        CHECK(same_floats(loader.render(DRR_METHOD_LIGHTFIELD, identity), borrowed));

        // A load that ends early leaves the view without a slab and changes nothing: the load stays
        // open, so the rest of the bytes can still come and complete it.
        REQUIRE(drr_slab_load_begin(ctx, 0, blob.size()) == DRR_OK);
        expect_render_refused(ctx, 0, DRR_METHOD_LIGHTFIELD, identity, pixels, DRR_ERR_STATE, "begin detaches");
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data(), blob.size() / 2) == DRR_OK);
        CHECK(drr_slab_load_end(ctx, 0) == DRR_ERR_TRUNCATED);
        expect_render_refused(ctx, 0, DRR_METHOD_LIGHTFIELD, identity, pixels, DRR_ERR_STATE, "truncated load");
        CHECK(drr_slab_load_end(ctx, 0) == DRR_ERR_TRUNCATED);
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data() + blob.size() / 2, blob.size() - blob.size() / 2) == DRR_OK);
        REQUIRE(drr_slab_load_end(ctx, 0) == DRR_OK);
        CHECK(same_floats(loader.render(DRR_METHOD_LIGHTFIELD, identity), borrowed));
        // Once attached, the load is over.
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data(), 1) == DRR_ERR_STATE);
        CHECK(drr_slab_load_end(ctx, 0) == DRR_ERR_STATE);

        // A whole but corrupt slab fails at the end, with the status attach gives it.
        const Blob corrupt = with_byte_flipped(blob, blob.size() - 1);
        REQUIRE(drr_slab_load_begin(ctx, 0, corrupt.size()) == DRR_OK);
        CHECK(drr_slab_load_chunk(ctx, 0, corrupt.data(), corrupt.size()) == DRR_OK);
        CHECK(drr_slab_load_end(ctx, 0) == DRR_ERR_CHECKSUM);
        expect_render_refused(ctx, 0, DRR_METHOD_LIGHTFIELD, identity, pixels, DRR_ERR_STATE, "corrupt load");

        // Detach, of a borrowed slab and of a load under way.
        REQUIRE(drr_attach_slab(ctx, 0, blob.data(), blob.size()) == DRR_OK);
        CHECK(drr_detach_slab(ctx, 0) == DRR_OK);
        expect_render_refused(ctx, 0, DRR_METHOD_LIGHTFIELD, identity, pixels, DRR_ERR_STATE, "detached");
        CHECK(drr_detach_slab(ctx, 0) == DRR_OK);  // nothing attached: nothing to do
        REQUIRE(drr_slab_load_begin(ctx, 0, blob.size()) == DRR_OK);
        CHECK(drr_detach_slab(ctx, 0) == DRR_OK);
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data(), 1) == DRR_ERR_STATE);
        CHECK(drr_detach_slab(ctx, 1) == DRR_ERR_CAPACITY);
        CHECK(drr_detach_slab(ctx, -1) == DRR_ERR_ARGUMENT);
    }
}

TEST_CASE("A slab loaded in chunks renders as the borrowed one, also from a bytewise copy of the context" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    Scene scene;
    Slab slab = build_slab(scene);
    REQUIRE(drr_attach_slab(scene.ctx(), 0, slab.blob.data(), slab.blob.size()) == DRR_OK);
    std::vector<std::vector<float>> borrowed;
    borrowed.push_back(scene.render(DRR_METHOD_LIGHTFIELD, identity));
    for (const drr_pose &pose : inside_poses) borrowed.push_back(scene.render(DRR_METHOD_LIGHTFIELD, pose));
    const auto renders_as_borrowed = [&](drr_context *ctx) {
        std::vector<float> image(scene.pixels());
        REQUIRE(drr_render(ctx, 0, DRR_METHOD_LIGHTFIELD, &identity, image.data(), image.size()) == DRR_OK);
        CHECK(same_floats(image, borrowed[0]));
        for (std::size_t k = 0; k < std::size(inside_poses); ++k) {
            REQUIRE(drr_render(ctx, 0, DRR_METHOD_LIGHTFIELD, &inside_poses[k], image.data(), image.size()) == DRR_OK);
            CHECK(same_floats(image, borrowed[k + 1]));
        }
    };

    Setup setup;
    setup.slab_buffer_bytes = slab.blob.size();
    Scene loader(setup);
    // Odd sizes, so that chunks end anywhere: inside the header, across its end, inside values.
    const std::size_t sizes[] = {1, 7, 4093, 2, 1000, 65537, 3, 64};
    std::size_t done = 0;
    REQUIRE(drr_slab_load_begin(loader.ctx(), 0, slab.blob.size()) == DRR_OK);
    for (std::size_t k = 0; done < slab.blob.size(); ++k) {
        const std::size_t bytes = std::min(sizes[k % std::size(sizes)], slab.blob.size() - done);
        REQUIRE(drr_slab_load_chunk(loader.ctx(), 0, slab.blob.data() + done, bytes) == DRR_OK);
        done += bytes;
    }
    REQUIRE(drr_slab_load_end(loader.ctx(), 0) == DRR_OK);
    // The loaded slab is the context's copy: the caller's blob may go (once no view borrows it).
    REQUIRE(drr_detach_slab(scene.ctx(), 0) == DRR_OK);
    slab.blob = Blob(0);
    renders_as_borrowed(loader.ctx());

    // The loaded slab lives inside the context, by offset: a copy of the context's bytes renders
    // from its own copy of the slab, not from the original's.
    Blob copy(loader.mem.size);
    std::memcpy(copy.data(), loader.mem.bytes, loader.mem.size);
    std::memset(loader.mem.bytes, 0, loader.mem.size);
    drr_context *copied = reinterpret_cast<drr_context *>(copy.data());
    renders_as_borrowed(copied);

    // A loaded slab goes with its CT, as a borrowed one does.
    Setup other;
    other.other_ct = true;
    const std::vector<int16_t> other_voxels = phantom_of(other);
    const drr_volume other_ct = describe_volume(phantom_n, spacing_mm, DRR_VOXEL_I16_HU, other_voxels.data());
    REQUIRE(drr_set_volume(copied, &other_ct, scene.setup.isocenter) == DRR_OK);
    expect_render_refused(copied, 0, DRR_METHOD_LIGHTFIELD, identity, scene.pixels(), DRR_ERR_STATE,
                          "loaded slab of the old CT");
}

TEST_CASE("Coverage: a pose just inside the slab renders, just outside is out of range and writes nothing" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    Scene scene;  // gantry 0: room x runs along the detector's u, and along the planes' u and s axes
    const Slab slab = build_slab(scene);
    const drr_slab_info &info = slab.info;
    REQUIRE(drr_attach_slab(scene.ctx(), 0, slab.blob.data(), slab.blob.size()) == DRR_OK);
    REQUIRE(scene.view.detector_u[0] == 1.0);
    const auto status_at = [&](double tx) {
        const drr_pose pose = {0, 0, 0, tx, 0, 0};
        std::vector<float> image(scene.pixels(), sentinel);
        const drr_status status = drr_render(scene.ctx(), 0, DRR_METHOD_LIGHTFIELD, &pose, image.data(), image.size());
        if (status != DRR_OK)
            CHECK(std::all_of(image.begin(), image.end(), [](float x) { return x == sentinel; }));
        return status;
    };

    for (double sign : {1.0, -1.0}) {
        CAPTURE(sign);
        // Moving the CT by tx along room x moves every ray, in the CT frame, by -tx along the planes'
        // u axis: the source's u is -tx and each pixel's s is its identity s minus tx. So the slab
        // covers tx up to the first of: pixel 0's s reaching s.first, u reaching u.first (and, for
        // negative tx, the last pixel's s reaching the last s, u reaching the last u).
        const double s_first_pixel = identity_pixel_on_image_plane(info, 0, 0)[0];
        const double s_last_pixel = identity_pixel_on_image_plane(info, scene.view.cols - 1, 0)[0];
        const double expected = sign > 0 ? std::min(s_first_pixel - info.s.first_mm, -info.u.first_mm)
                                         : std::max(s_last_pixel - last_mm(info.s), -last_mm(info.u));
        // The plan's margin: at least one sample of each plane beyond every pose searched.
        const double bound = sign > 0 ? search_space.hi[3] : search_space.lo[3];
        CHECK(sign * (expected - bound) >= std::min(image_mm, focal_mm) - 1e-9);

        // Bisection between the search bound (inside) and 200 mm away (outside).
        double in = bound, out = sign * 200.0;
        REQUIRE(status_at(in) == DRR_OK);
        REQUIRE(status_at(out) == DRR_ERR_RANGE);
        for (int step = 0; step < 80 && std::abs(out - in) > 1e-12; ++step) {
            const double mid = 0.5 * (in + out);
            (status_at(mid) == DRR_OK ? in : out) = mid;
        }
        CHECK(std::abs(in - expected) < 1e-9);
        CHECK(status_at(in - sign * 1e-6) == DRR_OK);
        CHECK(status_at(in + sign * 1e-6) == DRR_ERR_RANGE);
    }
    expect_render_refused(scene.ctx(), 0, DRR_METHOD_LIGHTFIELD, drr_pose{0, 0, 0, 200.0, 0, 0}, scene.pixels(),
                          DRR_ERR_RANGE, "200 mm off");
    expect_render_refused(scene.ctx(), 0, DRR_METHOD_LIGHTFIELD, drr_pose{0, 30.0, 0, 0, 0, 0}, scene.pixels(),
                          DRR_ERR_RANGE, "30 degrees off");
    // Out of range is the slab's limit, not the scene's: Siddon renders those poses.
    CHECK(largest(scene.render(DRR_METHOD_SIDDON, drr_pose{0, 30.0, 0, 0, 0, 0})) > 0.5);
}

TEST_CASE("A new CT, isocentre or view detaches the slabs made for the old one, and only those" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    Setup setup;
    setup.max_views = 2;  // both views the same imager: one slab fits both
    Scene scene(setup);
    const Slab slab = build_slab(scene);
    const auto attach_both = [&] {
        for (int v = 0; v < 2; ++v)
            REQUIRE(drr_attach_slab(scene.ctx(), v, slab.blob.data(), slab.blob.size()) == DRR_OK);
    };
    attach_both();
    const drr_pose &pose = inside_poses[2];
    const std::vector<float> image = scene.render(DRR_METHOD_LIGHTFIELD, pose, 0);
    CHECK(same_floats(scene.render(DRR_METHOD_LIGHTFIELD, pose, 1), image));
    const auto detached = [&](int view, const char *what) {
        expect_render_refused(scene.ctx(), view, DRR_METHOD_LIGHTFIELD, pose, scene.pixels(), DRR_ERR_STATE, what);
    };

    // The same CT and view again keep their slabs; so does a refused call.
    REQUIRE(drr_set_volume(scene.ctx(), &scene.volume, scene.setup.isocenter) == DRR_OK);
    REQUIRE(drr_set_view(scene.ctx(), 0, &scene.view) == DRR_OK);
    const double bad_isocenter[3] = {0.0, std::nan(""), 0.0};
    CHECK(drr_set_volume(scene.ctx(), &scene.volume, bad_isocenter) == DRR_ERR_NOT_FINITE);
    drr_view bad_view = scene.view;
    bad_view.cols = max_side + 1;
    CHECK(drr_set_view(scene.ctx(), 1, &bad_view) == DRR_ERR_CAPACITY);
    for (int v = 0; v < 2; ++v) CHECK(same_floats(scene.render(DRR_METHOD_LIGHTFIELD, pose, v), image));

    // Another view on view 1: its slab goes, view 0's stays; going back does not bring it back.
    drr_view other_view;
    REQUIRE(drr_view_from_gantry(sad_mm, sid_mm, 10.0, detector_cols, detector_rows, pitch_mm, &other_view) == DRR_OK);
    REQUIRE(drr_set_view(scene.ctx(), 1, &other_view) == DRR_OK);
    detached(1, "view 1 changed");
    CHECK(same_floats(scene.render(DRR_METHOD_LIGHTFIELD, pose, 0), image));
    REQUIRE(drr_set_view(scene.ctx(), 1, &scene.view) == DRR_OK);
    detached(1, "view 1 changed back");
    attach_both();

    // Another CT (one voxel changed) detaches both; the first CT again does not re-attach.
    const std::vector<int16_t> other_voxels = phantom_of([] {
        Setup s;
        s.other_ct = true;
        return s;
    }());
    const drr_volume other_ct = describe_volume(phantom_n, spacing_mm, DRR_VOXEL_I16_HU, other_voxels.data());
    REQUIRE(drr_set_volume(scene.ctx(), &other_ct, scene.setup.isocenter) == DRR_OK);
    detached(0, "other CT");
    detached(1, "other CT");
    REQUIRE(drr_set_volume(scene.ctx(), &scene.volume, scene.setup.isocenter) == DRR_OK);
    detached(0, "first CT again");
    attach_both();

    // The same CT about another isocentre.
    const double other_isocenter[3] = {0.0, 0.0, 1.0};
    REQUIRE(drr_set_volume(scene.ctx(), &scene.volume, other_isocenter) == DRR_OK);
    detached(0, "other isocentre");
    detached(1, "other isocentre");
}

TEST_CASE("16-bit slabs: U16 and F16 render as their float32 slab, to their rounding" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    Scene scene;
    const Slab f32 = build_slab(scene);
    const std::size_t count = slab_samples(f32.info);
    const float *samples = f32.samples();
    const float top = *std::max_element(samples, samples + count);
    REQUIRE(top > 0.0f);

    drr_slab_info u16_info = scene.plan(DRR_SLAB_U16);
    CHECK(u16_info.payload_bytes == count * sizeof(uint16_t));
    u16_info.scale = double(top) / 65535.0;
    std::vector<uint16_t> units(count);
    for (std::size_t k = 0; k < count; ++k) units[k] = uint16_t(std::lround(double(samples[k]) / u16_info.scale));
    const Slab u16 = make_slab(u16_info, units.data(), units.size() * sizeof(uint16_t));

    drr_slab_info f16_info = scene.plan(DRR_SLAB_F16);
    std::vector<uint16_t> halves(count);
    for (std::size_t k = 0; k < count; ++k) halves[k] = to_half(samples[k]);
    const Slab f16 = make_slab(f16_info, halves.data(), halves.size() * sizeof(uint16_t));

    // The slab's header keeps the scale and the value type.
    drr_slab_info read;
    REQUIRE(drr_slab_read_header(u16.blob.data(), u16.blob.size(), &read) == DRR_OK);
    check_same_info(read, u16.info);

    const auto render_with = [&](const Slab &slab, const drr_pose &pose) {
        REQUIRE(drr_attach_slab(scene.ctx(), 0, slab.blob.data(), slab.blob.size()) == DRR_OK);
        return scene.render(DRR_METHOD_LIGHTFIELD, pose);
    };
    // Interpolation weights sum to 1, so an image differs from the float32 one by at most the
    // samples' rounding: half a unit of scale for U16, 2^-11 relative (of at most `top`) for F16;
    // plus float rounding of the interpolation.
    const double slack = 1e-6 * double(top);
    std::vector<drr_pose> poses(std::begin(inside_poses), std::end(inside_poses));
    poses.push_back(identity);
    for (const drr_pose &pose : poses) {
        CAPTURE(pose.tx_mm);
        const std::vector<float> exact = render_with(f32, pose);
        const std::vector<float> units_image = render_with(u16, pose);
        const std::vector<float> half_image = render_with(f16, pose);
        for (std::size_t p = 0; p < exact.size(); ++p) {
            REQUIRE(std::abs(double(units_image[p]) - double(exact[p])) <= 0.5 * u16_info.scale + slack);
            REQUIRE(std::abs(double(half_image[p]) - double(exact[p])) <= std::ldexp(double(top), -11) + slack);
        }
    }
    // At the identity pose a U16 pixel is its sample's units times the scale, exactly.
    const std::vector<float> at_rest = render_with(u16, identity);
    const int iu = sample_at(u16.info.u, 0.0), iv = sample_at(u16.info.v, 0.0);
    const std::array<double, 2> anchor = identity_pixel_on_image_plane(u16.info, 0, 0);
    const int s0 = sample_at(u16.info.s, anchor[0]), t0 = sample_at(u16.info.t, anchor[1]);
    const std::size_t slice =
        (std::size_t(iu) * std::size_t(u16.info.v.count) + std::size_t(iv)) * slice_samples(u16.info);
    for (int b = 0; b < scene.view.rows; ++b)
        for (int a = 0; a < scene.view.cols; ++a) {
            const std::size_t k = slice + std::size_t(t0 + b) * std::size_t(u16.info.s.count) + std::size_t(s0 + a);
            REQUIRE(at_rest[std::size_t(b) * std::size_t(scene.view.cols) + std::size_t(a)] ==
                    float(units[k]) * float(u16_info.scale));
        }
}

// A slab sample integrates its whole line; a DRR pixel only the segment from the source to the
// pixel. A pose that pushes tissue past the detector plane must be out of range even while its
// rays stay inside the slab's samples.
TEST_CASE("Coverage: a pose that moves tissue across the detector plane is out of range" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD)) {
    std::vector<int16_t> voxels = textured_phantom(phantom_n);
    const drr_volume volume = describe_volume(phantom_n, spacing_mm, DRR_VOXEL_I16_HU, voxels.data());
    // The tissue box's lowest z face (voxels above the -900 HU air threshold), as drr_set_volume finds it.
    int lowest_k = phantom_n;
    for (std::size_t n = 0; n < voxels.size(); ++n)
        if (voxels[n] > -900) lowest_k = std::min(lowest_k, int(n / (std::size_t(phantom_n) * phantom_n)));
    const double tissue_low_z = volume.origin_mm[2] + (lowest_k - 0.5) * spacing_mm;
    // Gantry 0 (beam along -z) with the detector plane 6 mm below the tissue.
    const double sad = 300.0, sid = sad - tissue_low_z + 6.0;
    drr_view view;
    REQUIRE(drr_view_from_gantry(sad, sid, 0.0, 24, 20, 3.0, &view) == DRR_OK);
    ContextMemory mem(make_config(1, 1, 24, 20, lightfield_features));
    REQUIRE(drr_set_volume(mem.ctx, &volume, origin_point()) == DRR_OK);
    REQUIRE(drr_set_view(mem.ctx, 0, &view) == DRR_OK);
    drr_slab_info info;
    REQUIRE(drr_slab_plan(mem.ctx, 0, &search_space, focal_mm, 3.0 * sad / sid, DRR_SLAB_F32, &info) == DRR_OK);
    const std::vector<float> samples = render_slices(mem.ctx, info);
    const Slab slab = make_slab(info, samples.data(), samples.size() * sizeof(float));
    REQUIRE(drr_attach_slab(mem.ctx, 0, slab.blob.data(), slab.blob.size()) == DRR_OK);

    // tz moves the tissue towards the detector (room z = -(sid - sad)); it touches it at:
    const double touching = -(sid - sad) - tissue_low_z;  // -6 mm, beyond the search space's -3
    const auto status_at = [&](double tz) {
        const drr_pose pose = {0, 0, 0, 0, 0, tz};
        std::vector<float> image(std::size_t(view.cols) * view.rows, sentinel);
        const drr_status status = drr_render(mem.ctx, 0, DRR_METHOD_LIGHTFIELD, &pose, image.data(), image.size());
        if (status != DRR_OK) CHECK(std::all_of(image.begin(), image.end(), [](float x) { return x == sentinel; }));
        return status;
    };
    CHECK(status_at(touching + 1e-6) == DRR_OK);
    CHECK(status_at(touching - 1e-6) == DRR_ERR_RANGE);
    CHECK(status_at(touching - 1.0) == DRR_ERR_RANGE);
}
