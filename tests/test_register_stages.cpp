// SPDX-License-Identifier: Apache-2.0
// drr_register()'s coarse stage and its doubts: a light-field registration that starts beyond its
// slabs' coverage finds the pose through a ray-cast search on the binned images, within its
// budgets, with the same bits for any thread count; bad stage parameters get their own status;
// the result doubts a pose of another CT's radiographs, an unfinished search and a patient
// beyond the slabs.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

#include "api_support.hpp"
#include "slab_support.hpp"

using namespace drr::test;

namespace {

constexpr int n = 32, cols = 48, rows = 40;
constexpr double spacing = 2.0, pitch = 3.0;
constexpr uint32_t features = DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD | DRR_FEATURE_REGISTRATION;
// The slabs cover +-2 degrees and +-3 mm; the stage searches +-12 degrees and +-20 mm.
constexpr drr_search_space slab_space = {{-2, -2, -2, -3, -3, -3}, {2, 2, 2, 3, 3, 3}};
constexpr drr_search_space wide_space = {{-12, -12, -12, -20, -20, -20}, {12, 12, 12, 20, 20, 20}};
const drr_pose truth = {1.1, -0.7, 0.5, 1.9, -1.3, 0.9};
// About 9 mm of mTRE from the truth over the phantom, every parameter outside the slabs' coverage.
const drr_pose far_start = {-6.0, 5.0, 4.5, -9.0, 8.0, -7.5};

// Two views at +-45 degrees of the textured phantom, each with the slab of its own view attached.
struct Scene {
    std::vector<int16_t> voxels;
    drr_volume volume = describe_volume(n, spacing, DRR_VOXEL_I16_HU, voxels.data());
    ContextMemory mem;
    std::vector<lightfield::Slab> slabs;

    explicit Scene(int threads = 1, uint32_t configured = features, std::vector<int16_t> ct = textured_phantom(n))
        : voxels(std::move(ct)), mem(make_config(threads, 2, cols, rows, configured)) {
        REQUIRE(drr_set_volume(mem.ctx, &volume, origin_point()) == DRR_OK);
        for (int v = 0; v < 2; ++v) {
            drr_view view;
            REQUIRE(drr_view_from_gantry(300.0, 450.0, v == 0 ? -45.0 : 45.0, cols, rows, pitch, &view) == DRR_OK);
            REQUIRE(drr_set_view(mem.ctx, v, &view) == DRR_OK);
            if (!(configured & DRR_FEATURE_LIGHTFIELD)) continue;
            drr_slab_info info;
            REQUIRE(drr_slab_plan(mem.ctx, v, &slab_space, 8.0, 2.0, DRR_SLAB_F32, &info) == DRR_OK);
            const std::vector<float> samples = lightfield::render_slices(mem.ctx, info);
            slabs.push_back(lightfield::make_slab(info, samples.data(), samples.size() * sizeof(float)));
            REQUIRE(drr_attach_slab(mem.ctx, v, slabs.back().blob.data(), slabs.back().blob.size()) == DRR_OK);
        }
    }

    // Noise-free radiographs: the Siddon DRRs of both views at `pose`.
    std::vector<std::vector<float>> radiographs(const drr_pose &pose) {
        std::vector<std::vector<float>> images(2, std::vector<float>(std::size_t(cols) * rows));
        for (int v = 0; v < 2; ++v)
            REQUIRE(drr_render(mem.ctx, v, DRR_METHOD_SIDDON, &pose, images[v].data(), images[v].size()) == DRR_OK);
        return images;
    }
};

// Light field inside the slabs' space, two levels, and a Siddon stage over the wide space.
drr_register_params staged_params() {
    return staged_register_params(slab_space, wide_space, 0.02, 0.04, 3000, 1500);
}

double worst_error(const drr_pose &a, const drr_pose &b) {
    const double x[6] = {a.rx_deg, a.ry_deg, a.rz_deg, a.tx_mm, a.ty_mm, a.tz_mm};
    const double y[6] = {b.rx_deg, b.ry_deg, b.rz_deg, b.tx_mm, b.ty_mm, b.tz_mm};
    double worst = 0.0;
    for (int k = 0; k < 6; ++k) worst = std::fmax(worst, std::abs(x[k] - y[k]));
    return worst;
}

drr_status register_from(Scene &s, const std::vector<std::vector<float>> &images, const drr_register_params &p,
                         const drr_pose &start, drr_register_result *r) {
    const float *radiographs[2] = {images[0].data(), images[1].data()};
    return drr_register(s.mem.ctx, radiographs, &p, &start, r);
}

}  // namespace

TEST_CASE("A light-field registration from a start beyond its slabs finds the pose through a ray-cast coarse stage" *
          needs(features)) {
    Scene s;
    const std::vector<std::vector<float>> images = s.radiographs(truth);
    drr_register_params p = staged_params();
    drr_register_result r;
    // Without the stage, a light-field search over the wide space cannot render the start:
    // nothing to search from. (Inside the slabs' space the start would be clamped to its edge.)
    p.coarse_method = 0;
    p.search = wide_space;
    REQUIRE(register_from(s, images, p, far_start, &r) == DRR_OK);
    CHECK(r.outcome == DRR_REGISTER_DEGENERATE);
    CHECK(r.stage_evaluations == 0);
    // From the identity inside the slabs, the light field alone: what the stage must match.
    p = staged_params();
    p.coarse_method = 0;
    drr_register_result near;
    REQUIRE(register_from(s, images, p, lightfield::identity, &near) == DRR_OK);
    MESSAGE("light field from the identity: outcome ", near.outcome, ", evaluations ", near.evaluations,
            ", similarity ", near.similarity, ", error ", worst_error(near.pose, truth));
    // With it: converged on the truth, the stage's and the whole call's budgets kept.
    p = staged_params();
    REQUIRE(register_from(s, images, p, far_start, &r) == DRR_OK);
    MESSAGE("staged: outcome ", r.outcome, ", evaluations ", r.evaluations, " (stage ", r.stage_evaluations,
            ", binned ", r.coarse_evaluations, "), similarity ", r.similarity, ", error ", worst_error(r.pose, truth));
    CHECK(r.outcome == DRR_REGISTER_CONVERGED);
    CHECK(r.level == 0);
    CHECK(r.stage_evaluations > 0);
    CHECK(r.stage_evaluations <= p.coarse_max_evaluations);
    CHECK(r.coarse_evaluations > r.stage_evaluations);  // the light field's binned level ran too
    CHECK(r.evaluations <= p.max_evaluations);
    CHECK(r.drrs == 2 * r.evaluations);
    CHECK(r.probed == 1);
    CHECK(r.similarity > 0.99);
    // As close as the light field alone gets from the identity, inside the slabs: what these
    // coarse slabs allow (measured: 0.18 staged, 0.295 from the identity, degrees or mm).
    CHECK(worst_error(r.pose, truth) < 0.35);
    CHECK(worst_error(r.pose, truth) <= worst_error(near.pose, truth) + 0.05);
    // A stage too short to get inside the slabs' space still ends clamped into it, the light
    // field finishing from there: every evaluation counted, the stage's budget kept.
    p.coarse_max_evaluations = 5;
    REQUIRE(register_from(s, images, p, far_start, &r) == DRR_OK);
    CHECK(r.stage_evaluations == 5);
    CHECK(r.evaluations <= p.max_evaluations);
    CHECK(r.outcome != DRR_REGISTER_DEGENERATE);
}

TEST_CASE("The coarse stage gives the same pose, bit for bit, for 1 and 3 threads" * needs(features)) {
    drr_register_result one, three;
    {
        Scene s(1);
        REQUIRE(register_from(s, s.radiographs(truth), staged_params(), far_start, &one) == DRR_OK);
    }
    {
        Scene s(3);
        REQUIRE(register_from(s, s.radiographs(truth), staged_params(), far_start, &three) == DRR_OK);
    }
    CHECK(std::memcmp(&one.pose, &three.pose, sizeof one.pose) == 0);
    CHECK(std::memcmp(&one.similarity, &three.similarity, sizeof one.similarity) == 0);
    CHECK(one.evaluations == three.evaluations);
    CHECK(one.stage_evaluations == three.stage_evaluations);
}

TEST_CASE("Bad coarse-stage parameters get their own status, the context and the result untouched" * needs(features)) {
    Scene s;
    const std::vector<std::vector<float>> images = s.radiographs(truth);
    const float *radiographs[2] = {images[0].data(), images[1].data()};
    const auto refused = [&](const drr_register_params &p, drr_status expected, const char *what) {
        Unwritten<drr_register_result> r;
        expect_refused(s.mem, expected, what, [&] { return drr_register(s.mem.ctx, radiographs, &p, &far_start, &r.value); });
        CHECK_MESSAGE(!r.written(), what, ": result written");
    };
    drr_register_params p = staged_params();
    p.coarse_method = DRR_METHOD_LIGHTFIELD;
    refused(p, DRR_ERR_ARGUMENT, "a light-field stage");
    p.coarse_method = 7;
    refused(p, DRR_ERR_ARGUMENT, "an unknown method");
    p = staged_params();
    p.coarse_search.lo[2] = 13.0;
    refused(p, DRR_ERR_ARGUMENT, "lo above hi");
    p = staged_params();
    p.coarse_search.hi[4] = NAN;
    refused(p, DRR_ERR_NOT_FINITE, "a NaN bound");
    p = staged_params();
    p.coarse_search.hi[3] = 1e7;
    refused(p, DRR_ERR_ARGUMENT, "a bound drr_render() does not take");
    p = staged_params();
    p.coarse_max_evaluations = 0;
    refused(p, DRR_ERR_ARGUMENT, "no stage budget");
    p.coarse_max_evaluations = p.max_evaluations - DRR_FIRMNESS_EVALUATIONS;
    refused(p, DRR_ERR_ARGUMENT, "a stage budget leaving the search nothing");
    p.coarse_max_evaluations = p.max_evaluations - DRR_FIRMNESS_EVALUATIONS - 1;
    drr_register_result r;
    CHECK(drr_register(s.mem.ctx, radiographs, &p, &far_start, &r) == DRR_OK);
    // A stage with a ray caster the context was not configured with.
    if (compiled(DRR_FEATURE_TRILINEAR)) {
        p = staged_params();
        p.coarse_method = DRR_METHOD_TRILINEAR;
        refused(p, DRR_ERR_UNSUPPORTED, "a ray caster not configured");
    }
}

TEST_CASE("The result doubts radiographs of another CT, an unfinished search and a patient beyond the slabs" *
          needs(features)) {
    Scene s;
    const std::vector<std::vector<float>> images = s.radiographs(truth);
    // The right CT's radiographs set the bar: its similarity at the pose found, less a margin.
    drr_register_params p = staged_params();
    drr_register_result right;
    REQUIRE(register_from(s, images, p, far_start, &right) == DRR_OK);
    CHECK(right.doubts == 0u);  // nothing asked of the similarity yet
    p.min_similarity = 0.95 * right.similarity;
    REQUIRE(register_from(s, images, p, far_start, &right) == DRR_OK);
    CHECK(right.outcome == DRR_REGISTER_CONVERGED);
    CHECK(right.doubts == 0u);
    // Another patient imaged by the same views at the same pose (in a context of its own).
    Scene other(1, DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION, box_patient(n));
    const std::vector<std::vector<float>> foreign = other.radiographs(truth);
    drr_register_result wrong;
    REQUIRE(register_from(s, foreign, p, far_start, &wrong) == DRR_OK);
    MESSAGE("another CT: outcome ", wrong.outcome, ", similarity ", wrong.similarity, " against ", right.similarity,
            ", doubts ", wrong.doubts);
    CHECK((wrong.doubts & DRR_DOUBT_LOW_SIMILARITY) != 0u);
    // A budget that ends the search early.
    drr_register_params short_budget = p;
    short_budget.max_evaluations = 100;
    short_budget.coarse_max_evaluations = 40;
    drr_register_result cut;
    REQUIRE(register_from(s, images, short_budget, far_start, &cut) == DRR_OK);
    CHECK(cut.outcome == DRR_REGISTER_EVALUATION_BUDGET);
    CHECK((cut.doubts & DRR_DOUBT_OUTCOME) != 0u);
    // A patient 6 mm beyond the slabs' +-3 mm: the stage finds it out there, the light field ends on
    // the bound, and both say so.
    const drr_pose beyond = {truth.rx_deg, truth.ry_deg, truth.rz_deg, 9.0, truth.ty_mm, truth.tz_mm};
    drr_register_result out;
    REQUIRE(register_from(s, s.radiographs(beyond), p, far_start, &out) == DRR_OK);
    MESSAGE("beyond the slabs: outcome ", out.outcome, ", doubts ", out.doubts, ", tx ", out.pose.tx_mm);
    CHECK(out.outcome == DRR_REGISTER_AT_BOUND);
    CHECK((out.doubts & DRR_DOUBT_BEYOND_SEARCH) != 0u);
    CHECK((out.doubts & DRR_DOUBT_OUTCOME) != 0u);
    // A threshold that is not a number is refused.
    drr_register_params nan_bar = p;
    nan_bar.min_similarity = NAN;
    Unwritten<drr_register_result> r;
    expect_refused(s.mem, DRR_ERR_NOT_FINITE, "a NaN min_similarity", [&] {
        const float *radiographs[2] = {images[0].data(), images[1].data()};
        return drr_register(s.mem.ctx, radiographs, &nan_bar, &far_start, &r.value);
    });
    CHECK(!r.written());
}
