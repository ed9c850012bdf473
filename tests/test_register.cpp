// SPDX-License-Identifier: Apache-2.0
// drr_register() through the C API: a known pose recovered from noise-free Siddon radiographs,
// budgets kept, degenerate inputs and bad parameters reported, the same pose for any thread count.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "api_support.hpp"

using namespace drr::test;

namespace {

constexpr int n = 32, cols = 40, rows = 36;
constexpr double spacing = 2.0;

// Two oblique views (gantry -45 and +45 degrees) of a textured phantom, with registration.
struct Setup {
    std::vector<int16_t> voxels;
    drr_volume volume = describe_volume(n, spacing, DRR_VOXEL_I16_HU, voxels.data());
    ContextMemory mem;

    explicit Setup(int threads = 1, uint32_t features = DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION, int bins = 32,
                   std::vector<int16_t> ct = textured_phantom(n))
        : voxels(std::move(ct)), mem(config(threads, features, bins)) {
        REQUIRE(drr_set_volume(mem.ctx, &volume, origin_point()) == DRR_OK);
        for (int v = 0; v < 2; ++v) {
            drr_view view;
            REQUIRE(drr_view_from_gantry(300.0, 450.0, v == 0 ? -45.0 : 45.0, cols, rows, 2.5, &view) == DRR_OK);
            REQUIRE(drr_set_view(mem.ctx, v, &view) == DRR_OK);
        }
    }
    static drr_config config(int threads, uint32_t features, int bins) {
        drr_config cfg = make_config(threads, 2, cols, rows, features);
        cfg.histogram_bins = (features & DRR_FEATURE_REGISTRATION) ? bins : 0;
        return cfg;
    }
    // The Siddon DRRs of both views at `pose`: noise-free radiographs.
    std::vector<std::vector<float>> radiographs(const drr_pose &pose) {
        std::vector<std::vector<float>> images(2, std::vector<float>(std::size_t(cols) * rows));
        for (int v = 0; v < 2; ++v)
            REQUIRE(drr_render(mem.ctx, v, DRR_METHOD_SIDDON, &pose, images[v].data(), images[v].size()) == DRR_OK);
        return images;
    }
};

drr_register_params params(int32_t measure, int max_evaluations = 2000) {
    drr_register_params p;
    std::memset(&p, 0, sizeof p);
    p.struct_size = sizeof p;
    p.measure = measure;
    p.method = DRR_METHOD_SIDDON;
    p.views = 2;
    p.optimizer = DRR_OPTIMIZER_BEST_NEIGHBOUR;
    p.levels = 1;
    for (int k = 0; k < 6; ++k) {
        p.search.lo[k] = k < 3 ? -5.0 : -10.0;
        p.search.hi[k] = k < 3 ? 5.0 : 10.0;
        p.initial_step[k] = k < 3 ? 2.0 : 4.0;
        p.final_step[k] = k < 3 ? 0.02 : 0.04;
    }
    p.firmness = measure != DRR_MEASURE_MUTUAL_INFORMATION;
    p.max_evaluations = max_evaluations;
    return p;
}

const drr_pose identity = {0, 0, 0, 0, 0, 0};
const drr_pose truth = {1.37, -0.83, 0.61, 2.29, -1.71, 1.13};  // off the search's step lattice

double pose_error(const drr_pose &a, const drr_pose &b, int k) {
    const double x[6] = {a.rx_deg, a.ry_deg, a.rz_deg, a.tx_mm, a.ty_mm, a.tz_mm};
    const double y[6] = {b.rx_deg, b.ry_deg, b.rz_deg, b.tx_mm, b.ty_mm, b.tz_mm};
    return std::abs(x[k] - y[k]);
}

// The largest error over the parameters not in `skip` (bit k: parameter k).
double worst_error(const drr_pose &a, const drr_pose &b, uint32_t skip = 0) {
    double worst = 0.0;
    for (int k = 0; k < 6; ++k)
        if (!(skip & (1u << k))) worst = std::max(worst, pose_error(a, b, k));
    return worst;
}

// The corner of the search space with every parameter at its low (or high) bound.
drr_pose corner_of(const drr_search_space &search, bool high) {
    drr_pose corner;
    double *c = &corner.rx_deg;
    for (int k = 0; k < 6; ++k) c[k] = high ? search.hi[k] : search.lo[k];
    return corner;
}

// The figures a report quotes: outcome, evaluations, similarity, error from `expected`.
void report(const std::string &what, const drr_register_result &r, const drr_pose &expected) {
    MESSAGE(what, ": outcome ", r.outcome, ", evaluations ", r.evaluations, ", similarity ", r.similarity,
            ", pose error ", worst_error(r.pose, expected), ", at_bound ", r.at_bound, ", probed ", r.probed, ", weak ",
            r.weak, ", weakest firmness ", r.weakest_firmness);
}

drr_register_result run(Setup &s, const std::vector<std::vector<float>> &images, const drr_register_params &p,
                        const drr_pose &start = identity) {
    const float *radiographs[2] = {images[0].data(), images[1].data()};
    drr_register_result r;
    const drr_status status = drr_register(s.mem.ctx, radiographs, &p, &start, &r);
    REQUIRE_MESSAGE(status == DRR_OK, drr_status_string(status));
    return r;
}

}  // namespace

TEST_CASE("Registration recovers a known pose from noise-free Siddon radiographs of two views" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION)) {
    Setup s;
    const std::vector<std::vector<float>> images = s.radiographs(truth);
    for (int32_t measure : {DRR_MEASURE_NCC, DRR_MEASURE_GRADIENT_CORRELATION})
        for (int32_t optimizer : {DRR_OPTIMIZER_BEST_NEIGHBOUR, DRR_OPTIMIZER_NELDER_MEAD})
            for (int32_t levels : {1, 2}) {
                CAPTURE(measure);
                CAPTURE(optimizer);
                CAPTURE(levels);
                drr_register_params p = params(measure);
                p.optimizer = optimizer;
                p.levels = levels;
                const drr_register_result r = run(s, images, p);
                CHECK(r.outcome == DRR_REGISTER_CONVERGED);
                CHECK(r.levels == levels);
                CHECK(r.level == 0);
                CHECK(r.evaluations <= 2000);
                CHECK(r.drrs == 2 * r.evaluations);
                // The binned level did part of the work (and only with two levels).
                CHECK((r.coarse_evaluations > 0) == (levels == 2));
                CHECK(r.coarse_evaluations < r.evaluations);
                CHECK(r.similarity > 0.999);
                for (int k = 0; k < 6; ++k) {
                    CAPTURE(k);
                    CHECK(pose_error(r.pose, truth, k) < 0.1);
                }
            }
}

TEST_CASE("Registration with masks, coarse to fine: the masked-out pixels do not count at any level" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION)) {
    Setup s;
    std::vector<std::vector<float>> images = s.radiographs(truth);
    // View 1's left third is garbage (a bright block) and masked out; so is one pixel of view 0.
    std::vector<uint8_t> mask0(images[0].size(), 1), mask1(images[1].size(), 1);
    mask0[std::size_t(rows / 2) * cols + cols / 2] = 0;
    for (int b = 0; b < rows; ++b)
        for (int a = 0; a < cols / 3; ++a) {
            images[1][std::size_t(b) * cols + a] = 50.0f;
            mask1[std::size_t(b) * cols + a] = 0;
        }
    const uint8_t *masks[2] = {mask0.data(), mask1.data()};
    for (int32_t measure : {DRR_MEASURE_NCC, DRR_MEASURE_GRADIENT_CORRELATION}) {
        CAPTURE(measure);
        drr_register_params p = params(measure);
        p.optimizer = DRR_OPTIMIZER_NELDER_MEAD;
        p.levels = 2;
        p.masks = masks;
        const drr_register_result r = run(s, images, p);
        CHECK(r.outcome == DRR_REGISTER_CONVERGED);
        CHECK(r.coarse_evaluations > 0);
        for (int k = 0; k < 6; ++k) {
            CAPTURE(k);
            CHECK(pose_error(r.pose, truth, k) < 0.15);
        }
        // Without the masks the block pulls the pose away.
        p.masks = nullptr;
        const drr_register_result unmasked = run(s, images, p);
        CHECK(worst_error(unmasked.pose, truth) > 0.15);
    }
}

TEST_CASE("Registration: a budget spent just as a binned level converges reports that level, unprobed" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION)) {
    Setup s;
    const std::vector<std::vector<float>> images = s.radiographs(truth);
    for (int32_t optimizer : {DRR_OPTIMIZER_BEST_NEIGHBOUR, DRR_OPTIMIZER_NELDER_MEAD}) {
        CAPTURE(optimizer);
        drr_register_params p = params(DRR_MEASURE_NCC);
        p.optimizer = optimizer;
        p.levels = 2;
        const drr_register_result whole = run(s, images, p);
        REQUIRE(whole.coarse_evaluations > 0);
        // Exactly the binned level's evaluations, and the probes' kept back.
        p.max_evaluations = whole.coarse_evaluations + DRR_FIRMNESS_EVALUATIONS;
        const drr_register_result cut = run(s, images, p);
        CHECK(cut.outcome == DRR_REGISTER_EVALUATION_BUDGET);
        CHECK(cut.level == 1);
        CHECK(cut.evaluations == whole.coarse_evaluations);
        CHECK(cut.coarse_evaluations == whole.coarse_evaluations);
        CHECK(cut.probed == 0);  // the probes compare full-resolution costs; there is none here
        // Its similarity is the binned level's: that of its pose on a binned-only run.
        drr_register_params coarse_only = p;
        coarse_only.firmness = 0;
        coarse_only.max_evaluations = whole.coarse_evaluations;
        const drr_register_result same = run(s, images, coarse_only);
        CHECK(same.level == 1);
        CHECK(std::memcmp(&same.pose, &cut.pose, sizeof cut.pose) == 0);
        CHECK(same.similarity == cut.similarity);
    }
}

TEST_CASE("Registration runs only the levels the images support" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION)) {
    Setup s;
    const std::vector<std::vector<float>> images = s.radiographs(truth);
    // 40 x 36 pixels: binned once 20 x 18, twice 10 x 9 (below DRR_MIN_LEVEL_PIXELS).
    drr_register_params p = params(DRR_MEASURE_NCC);
    p.levels = 3;
    const drr_register_result r = run(s, images, p);
    CHECK(r.levels == 2);
    CHECK(r.outcome == DRR_REGISTER_CONVERGED);
    // A radiograph whose contrast lives in single pixels (a checkerboard) is flat when binned:
    // full resolution only.
    std::vector<std::vector<float>> checkers = images;
    for (int b = 0; b < rows; ++b)
        for (int a = 0; a < cols; ++a) checkers[1][std::size_t(b) * cols + a] = float((a + b) % 2);
    p.max_evaluations = 40;
    const drr_register_result flat = run(s, checkers, p);
    CHECK(flat.levels == 1);
    CHECK(flat.coarse_evaluations == 0);
    CHECK(flat.outcome == DRR_REGISTER_EVALUATION_BUDGET);
}

TEST_CASE("Registration keeps its evaluation and time budgets" * needs(DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION)) {
    Setup s;
    const std::vector<std::vector<float>> images = s.radiographs(truth);
    for (int32_t optimizer : {DRR_OPTIMIZER_BEST_NEIGHBOUR, DRR_OPTIMIZER_NELDER_MEAD})
        for (int32_t levels : {1, 2, 3})
            for (int budget : {1, 5, 30, 70}) {
                CAPTURE(optimizer);
                CAPTURE(levels);
                CAPTURE(budget);
                drr_register_params p = params(DRR_MEASURE_NCC, budget);
                p.optimizer = optimizer;
                p.levels = levels;
                p.firmness = 0;
                const drr_register_result r = run(s, images, p);
                CHECK(r.outcome == DRR_REGISTER_EVALUATION_BUDGET);
                CHECK(r.evaluations == budget);
                CHECK(r.coarse_evaluations <= budget);
                CHECK(r.drrs == 2 * budget);
                // With the probes: their evaluations come out of the same budget.
                if (budget > DRR_FIRMNESS_EVALUATIONS) {
                    p.firmness = 1;
                    const drr_register_result f = run(s, images, p);
                    CHECK(f.outcome == DRR_REGISTER_EVALUATION_BUDGET);
                    CHECK(f.evaluations <= budget);
                }
            }
    // A clock that advances one second each time it is read: the budget of 3 s ends the search
    // after a few rounds, between rounds.
    struct Ticks {
        double now = 0;
        static double read(void *self) { return static_cast<Ticks *>(self)->now += 1.0; }
    } ticks;
    drr_register_params p = params(DRR_MEASURE_NCC);
    p.max_seconds = 3.0;
    p.clock = &Ticks::read;
    p.clock_user = &ticks;
    const drr_register_result r = run(s, images, p);
    CHECK(r.outcome == DRR_REGISTER_TIME_BUDGET);
    CHECK(r.seconds >= 3.0);
    CHECK(r.evaluations <= 1 + 3 * 12);
}

TEST_CASE("Registration: a pose beyond the search space ends on its bound and says so" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION)) {
    Setup s;
    drr_pose far = truth;
    far.tx_mm = 6.0;
    const std::vector<std::vector<float>> images = s.radiographs(far);
    drr_register_params p = params(DRR_MEASURE_NCC);
    p.search.hi[3] = 4.0;
    const drr_register_result r = run(s, images, p);
    CHECK(r.outcome == DRR_REGISTER_AT_BOUND);
    CHECK(r.at_bound == (1u << 3));
    CHECK(r.pose.tx_mm == 4.0);
}

TEST_CASE("Registration under bad conditions: a blank or a constant radiograph is degenerate, at no cost" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION)) {
    Setup s;
    const std::vector<std::vector<float>> clean = s.radiographs(truth);
    // drr.h: a radiograph without contrast is DRR_OK with outcome DRR_REGISTER_DEGENERATE, the
    // pose the start pose and no level planned; the contrast check runs before any evaluation.
    for (float level : {0.0f, 0.25f})
        for (int flat_views : {1, 2})
            for (int32_t measure : {DRR_MEASURE_NCC, DRR_MEASURE_GRADIENT_CORRELATION, DRR_MEASURE_MUTUAL_INFORMATION})
                for (int32_t levels : {1, 2}) {
                    CAPTURE(level);
                    CAPTURE(flat_views);
                    CAPTURE(measure);
                    CAPTURE(levels);
                    std::vector<std::vector<float>> images = clean;
                    for (int v = 2 - flat_views; v < 2; ++v) std::fill(images[v].begin(), images[v].end(), level);
                    drr_register_params p = params(measure);
                    p.levels = levels;
                    const drr_register_result r = run(s, images, p, truth);
                    CHECK(r.outcome == DRR_REGISTER_DEGENERATE);
                    CHECK(std::memcmp(&r.pose, &truth, sizeof truth) == 0);
                    CHECK(r.evaluations == 0);
                    CHECK(r.coarse_evaluations == 0);
                    CHECK(r.drrs == 0);
                    CHECK(r.levels == 0);
                    CHECK(r.at_bound == 0u);
                    CHECK(r.probed == 0);
                    if (flat_views == 2 && levels == 2) report(level == 0.0f ? "blank" : "constant", r, truth);
                }
}

TEST_CASE("Registration: the same pose and similarity, bit for bit, for 1 and 3 threads" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION)) {
    Setup one(1), three(3);
    const std::vector<std::vector<float>> images = one.radiographs(truth);
    for (int32_t measure : {DRR_MEASURE_NCC, DRR_MEASURE_GRADIENT_CORRELATION, DRR_MEASURE_MUTUAL_INFORMATION}) {
        CAPTURE(measure);
        // To convergence and through the firmness probes (NCC and GC), with either optimizer, coarse to fine.
        drr_register_params p = params(measure, 3000);
        p.optimizer = measure == DRR_MEASURE_GRADIENT_CORRELATION ? DRR_OPTIMIZER_NELDER_MEAD : DRR_OPTIMIZER_BEST_NEIGHBOUR;
        p.levels = measure == DRR_MEASURE_NCC ? 1 : 2;
        const drr_register_result a = run(one, images, p);
        const drr_register_result b = run(three, images, p);
        CHECK(a.outcome == DRR_REGISTER_CONVERGED);
        CHECK(a.probed == (measure != DRR_MEASURE_MUTUAL_INFORMATION));
        CHECK(std::memcmp(&a.pose, &b.pose, sizeof a.pose) == 0);
        CHECK(std::memcmp(&a.similarity, &b.similarity, sizeof a.similarity) == 0);
        CHECK(std::memcmp(a.firmness, b.firmness, sizeof a.firmness) == 0);
        CHECK(std::memcmp(a.weakest_direction, b.weakest_direction, sizeof a.weakest_direction) == 0);
        CHECK(a.weak == b.weak);
        CHECK(a.evaluations == b.evaluations);
        CHECK(a.drrs == b.drrs);
    }
}

TEST_CASE("Registration: bad calls get their own status and leave the result untouched" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD | DRR_FEATURE_REGISTRATION)) {
    Setup s;
    const std::vector<std::vector<float>> images = s.radiographs(truth);
    const float *radiographs[2] = {images[0].data(), images[1].data()};
    // A call that must be refused with `expected`, leaving the context's bytes and the result alone.
    const auto refused_call = [](const ContextMemory &mem, drr_context *ctx, const float *const *images,
                                 const drr_register_params *p, const drr_pose *start, drr_status expected,
                                 const char *what) {
        Unwritten<drr_register_result> r;
        expect_refused(mem, expected, what, [&] { return drr_register(ctx, images, p, start, &r.value); });
        CHECK_MESSAGE(!r.written(), what, ": result written");
    };
    const auto refused = [&](const Setup &setup, const drr_register_params &p, drr_status expected,
                             const drr_pose &start = identity) {
        refused_call(setup.mem, setup.mem.ctx, radiographs, &p, &start, expected, "bad parameters");
    };
    drr_register_params p = params(DRR_MEASURE_NCC);
    p.struct_size = 4;
    refused(s, p, DRR_ERR_ARGUMENT);
    p = params(7);
    refused(s, p, DRR_ERR_ARGUMENT);
    p = params(DRR_MEASURE_NCC);
    p.views = 3;
    refused(s, p, DRR_ERR_CAPACITY);
    p = params(DRR_MEASURE_NCC);
    p.final_step[4] = 0.0;
    refused(s, p, DRR_ERR_ARGUMENT);
    p = params(DRR_MEASURE_NCC);
    p.initial_step[0] = 0.001;  // below the final step
    refused(s, p, DRR_ERR_ARGUMENT);
    p = params(DRR_MEASURE_NCC);
    p.search.lo[2] = NAN;
    refused(s, p, DRR_ERR_NOT_FINITE);
    p = params(DRR_MEASURE_NCC);
    p.search.hi[3] = inf_value;
    refused(s, p, DRR_ERR_NOT_FINITE);
    p = params(DRR_MEASURE_NCC);
    p.initial_step[1] = nan_value;
    refused(s, p, DRR_ERR_NOT_FINITE);
    p = params(DRR_MEASURE_NCC);
    p.final_step[5] = inf_value;
    refused(s, p, DRR_ERR_NOT_FINITE);
    // A time budget that is not a number of seconds, with a clock to measure it.
    for (double seconds : {nan_value, inf_value}) {
        CAPTURE(seconds);
        p = params(DRR_MEASURE_NCC);
        p.max_seconds = seconds;
        p.clock = [](void *) { return 0.0; };
        refused(s, p, DRR_ERR_NOT_FINITE);
    }
    // A clock whose first reading is not a time: refused before any work (binning, gradients) is
    // done in the context's buffers.
    for (int32_t measure : {DRR_MEASURE_NCC, DRR_MEASURE_GRADIENT_CORRELATION}) {
        CAPTURE(measure);
        p = params(measure);
        p.levels = 2;
        p.max_seconds = 1.0;
        p.clock = [](void *) { return nan_value; };
        refused(s, p, DRR_ERR_NOT_FINITE);
    }
    // A start pose with a NaN or an infinity.
    for (double bad : {nan_value, -inf_value})
        for (double drr_pose::*parameter : {&drr_pose::rx_deg, &drr_pose::ry_deg, &drr_pose::rz_deg, &drr_pose::tx_mm,
                                            &drr_pose::ty_mm, &drr_pose::tz_mm}) {
            CAPTURE(bad);
            drr_pose start = identity;
            start.*parameter = bad;
            refused(s, params(DRR_MEASURE_NCC), DRR_ERR_NOT_FINITE, start);
        }
    p = params(DRR_MEASURE_NCC);
    p.search.lo[5] = 11.0;  // above hi
    refused(s, p, DRR_ERR_ARGUMENT);
    p = params(DRR_MEASURE_NCC);
    p.max_evaluations = 0;
    refused(s, p, DRR_ERR_ARGUMENT);
    p = params(DRR_MEASURE_NCC);
    p.max_evaluations = DRR_FIRMNESS_EVALUATIONS;  // no room for a search beside the probes
    refused(s, p, DRR_ERR_ARGUMENT);
    p.firmness = 2;
    p.max_evaluations = 100;
    refused(s, p, DRR_ERR_ARGUMENT);
    p = params(DRR_MEASURE_MUTUAL_INFORMATION);
    p.firmness = 1;  // a binned measure's curvature is noise
    refused(s, p, DRR_ERR_UNSUPPORTED);
    for (int32_t optimizer : {0, 3}) {
        p = params(DRR_MEASURE_NCC);
        p.optimizer = optimizer;
        refused(s, p, DRR_ERR_ARGUMENT);
    }
    for (int32_t levels : {0, DRR_MAX_REGISTER_LEVELS + 1}) {
        p = params(DRR_MEASURE_NCC);
        p.levels = levels;
        refused(s, p, DRR_ERR_ARGUMENT);
    }
    p = params(DRR_MEASURE_NCC);
    p.max_seconds = 1.0;  // without a clock
    refused(s, p, DRR_ERR_ARGUMENT);
    p = params(DRR_MEASURE_NCC);
    p.method = DRR_METHOD_TRILINEAR;
    refused(s, p, DRR_ERR_UNSUPPORTED);
    p = params(DRR_MEASURE_NCC);
    p.method = DRR_METHOD_LIGHTFIELD;
    refused(s, p, DRR_ERR_UNSUPPORTED);

    // NULLs: no context is out of order, any other NULL an argument.
    const drr_register_params good = params(DRR_MEASURE_NCC);
    refused_call(s.mem, nullptr, radiographs, &good, &identity, DRR_ERR_STATE, "NULL context");
    refused_call(s.mem, s.mem.ctx, nullptr, &good, &identity, DRR_ERR_ARGUMENT, "NULL radiographs");
    refused_call(s.mem, s.mem.ctx, radiographs, nullptr, &identity, DRR_ERR_ARGUMENT, "NULL params");
    refused_call(s.mem, s.mem.ctx, radiographs, &good, nullptr, DRR_ERR_ARGUMENT, "NULL start");
    expect_refused(s.mem, DRR_ERR_ARGUMENT, "NULL result",
                   [&] { return drr_register(s.mem.ctx, radiographs, &good, &identity, nullptr); });
    for (int v = 0; v < 2; ++v) {
        CAPTURE(v);
        const float *missing[2] = {radiographs[0], radiographs[1]};
        missing[v] = nullptr;
        refused_call(s.mem, s.mem.ctx, missing, &good, &identity, DRR_ERR_ARGUMENT, "NULL radiograph of a view in use");
    }
    // A view not in use needs none.
    const float *first_only[2] = {radiographs[0], nullptr};
    drr_register_params one_view = params(DRR_MEASURE_NCC, 1);
    one_view.views = 1;
    one_view.firmness = 0;
    drr_register_result r;
    CHECK(drr_register(s.mem.ctx, first_only, &one_view, &identity, &r) == DRR_OK);
    CHECK(r.evaluations == 1);

    // Out of order: no volume, a view in use never set, a light field without its slabs.
    {
        ContextMemory fresh(Setup::config(1, DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION, 32));
        refused_call(fresh, fresh.ctx, radiographs, &good, &identity, DRR_ERR_STATE, "no volume");
        REQUIRE(drr_set_volume(fresh.ctx, &s.volume, origin_point()) == DRR_OK);
        refused_call(fresh, fresh.ctx, radiographs, &good, &identity, DRR_ERR_STATE, "no view");
        drr_view view;
        REQUIRE(drr_view_from_gantry(300.0, 450.0, -45.0, cols, rows, 2.5, &view) == DRR_OK);
        REQUIRE(drr_set_view(fresh.ctx, 0, &view) == DRR_OK);
        refused_call(fresh, fresh.ctx, radiographs, &good, &identity, DRR_ERR_STATE, "view 1 never set");
    }
    Setup lightfield(1, DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD | DRR_FEATURE_REGISTRATION);
    p = params(DRR_MEASURE_NCC);
    p.method = DRR_METHOD_LIGHTFIELD;
    refused(lightfield, p, DRR_ERR_STATE);

    Setup no_mi(1, DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION, 0);
    refused(no_mi, params(DRR_MEASURE_MUTUAL_INFORMATION), DRR_ERR_UNSUPPORTED);
    Setup no_registration(1, DRR_FEATURE_SIDDON);
    refused(no_registration, params(DRR_MEASURE_NCC), DRR_ERR_UNSUPPORTED);

    // Configurations: bins without registration, registration without a rendering method.
    drr_config cfg = make_config(1, 2, cols, rows, DRR_FEATURE_SIDDON);
    cfg.histogram_bins = 32;
    CHECK(drr_context_size(&cfg) == 0);
    cfg = make_config(1, 2, cols, rows, DRR_FEATURE_REGISTRATION);
    CHECK(drr_context_size(&cfg) == 0);
    cfg = make_config(1, 2, cols, rows, DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION);
    cfg.histogram_bins = 1;
    CHECK(drr_context_size(&cfg) == 0);
    // Registration costs its buffers only when configured.
    const drr_config plain = make_config(1, 2, cols, rows, DRR_FEATURE_SIDDON);
    cfg.histogram_bins = 0;
    CHECK(drr_context_size(&cfg) >= drr_context_size(&plain) + 2 * std::size_t(cols) * rows * sizeof(float));
}

TEST_CASE("Registration says which parameters the views hold weakly: with one view, the depth" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION)) {
    // One AP view (gantry 0: the beam runs along room z), then the two oblique views.
    std::vector<int16_t> voxels = textured_phantom(n);
    const drr_volume volume = describe_volume(n, spacing, DRR_VOXEL_I16_HU, voxels.data());
    drr_config cfg = make_config(1, 1, cols, rows, DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION);
    ContextMemory one_view(cfg);
    REQUIRE(drr_set_volume(one_view.ctx, &volume, origin_point()) == DRR_OK);
    drr_view ap;
    REQUIRE(drr_view_from_gantry(300.0, 450.0, 0.0, cols, rows, 2.5, &ap) == DRR_OK);
    REQUIRE(drr_set_view(one_view.ctx, 0, &ap) == DRR_OK);
    std::vector<float> image(std::size_t(cols) * rows);
    REQUIRE(drr_render(one_view.ctx, 0, DRR_METHOD_SIDDON, &truth, image.data(), image.size()) == DRR_OK);
    drr_register_params p = params(DRR_MEASURE_NCC);
    p.views = 1;
    const float *radiograph[1] = {image.data()};
    drr_register_result r;
    REQUIRE(drr_register(one_view.ctx, radiograph, &p, &identity, &r) == DRR_OK);
    REQUIRE(r.outcome == DRR_REGISTER_CONVERGED);
    REQUIRE(r.probed == 1);
    // The depth (tz for an AP view) is held over ten times less firmly than any other parameter.
    CHECK(r.weak == (1u << 5));  // tz
    for (int k = 0; k < 5; ++k) CHECK(r.firmness[k] > 10.0 * r.firmness[5]);

    // An oblique view (gantry -45 degrees, SAD 1000: little magnification change with depth) cannot
    // see the translation along its beam, which runs
    // along room (-sin 45, 0, cos 45): a mix of tx and tz, each held firmly on its own.
    drr_view oblique;
    REQUIRE(drr_view_from_gantry(1000.0, 1500.0, -45.0, cols, rows, 2.5, &oblique) == DRR_OK);
    REQUIRE(drr_set_view(one_view.ctx, 0, &oblique) == DRR_OK);
    REQUIRE(drr_render(one_view.ctx, 0, DRR_METHOD_SIDDON, &truth, image.data(), image.size()) == DRR_OK);
    drr_register_result o;
    REQUIRE(drr_register(one_view.ctx, radiograph, &p, &identity, &o) == DRR_OK);
    REQUIRE(o.probed == 1);
    CHECK(o.weak == ((1u << 3) | (1u << 5)));  // tx and tz
    CHECK(std::abs(std::abs(o.weakest_direction[3]) - std::sqrt(0.5)) < 0.1);
    CHECK(std::abs(std::abs(o.weakest_direction[5]) - std::sqrt(0.5)) < 0.1);
    CHECK(o.weakest_direction[3] * o.weakest_direction[5] < 0.0);  // opposite signs: (-sin, cos)
    CHECK(o.weakest_firmness < 0.1 * std::min(o.firmness[3], o.firmness[5]));
    // Two views in one gantry plane hold the rotation about their common axis (ry) less firmly
    // than the rest, but not weakly; nothing else is weak.

    Setup two;
    const drr_register_result both = run(two, two.radiographs(truth), params(DRR_MEASURE_NCC));
    REQUIRE(both.probed == 1);
    CHECK(both.weak == 0u);
    // A search that runs out of evaluations is still probed: the probes' evaluations were kept.
    const drr_register_result tight = run(two, two.radiographs(truth), params(DRR_MEASURE_NCC, both.evaluations - 20));
    CHECK(tight.outcome == DRR_REGISTER_EVALUATION_BUDGET);
    CHECK(tight.probed == 1);
    CHECK(tight.evaluations == both.evaluations - 20);
    // Without firmness asked for: no probes, nothing weak.
    drr_register_params unprobed = params(DRR_MEASURE_NCC);
    unprobed.firmness = 0;
    const drr_register_result quick = run(two, two.radiographs(truth), unprobed);
    CHECK(quick.outcome == DRR_REGISTER_CONVERGED);
    CHECK(quick.probed == 0);
    CHECK(quick.weak == 0u);
    CHECK(quick.evaluations == both.evaluations - DRR_FIRMNESS_EVALUATIONS);
}

TEST_CASE("Registration under bad conditions: saturated pixels still converge, near the truth" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION)) {
    Setup s;
    const std::vector<std::vector<float>> clean = s.radiographs(truth);
    // A detector saturated over its brightest third: the lowest third of the line integrals (the
    // air around the body and its thin rim) clipped to one value. The body inside keeps its
    // contrast, so no level is degenerate and the cost keeps one peak inside the search space:
    // every measure converges there, a little off the truth (the DRRs keep the rim the radiographs
    // lost) and at a lower similarity than the clean radiographs reach (best-neighbour). Measured
    // (best-neighbour, Nelder-Mead): NCC 0.9979 at 0.20 / 0.20 off, gradient correlation 0.9885 at
    // 0.19 / 0.17, mutual information 2.41 / 2.44 at 0.63 / 0.34 (clean: 1.000, 0.9999, 2.53).
    std::vector<std::vector<float>> saturated = clean;
    for (auto &image : saturated) {
        std::vector<float> sorted = image;
        std::sort(sorted.begin(), sorted.end());
        const float clip = sorted[sorted.size() / 3];
        for (float &x : image) x = std::max(x, clip);
    }
    for (int32_t measure : {DRR_MEASURE_NCC, DRR_MEASURE_GRADIENT_CORRELATION, DRR_MEASURE_MUTUAL_INFORMATION}) {
        drr_register_params p = params(measure, 3000);
        p.levels = 2;
        const drr_register_result right = run(s, clean, p);  // best-neighbour
        for (int32_t optimizer : {DRR_OPTIMIZER_BEST_NEIGHBOUR, DRR_OPTIMIZER_NELDER_MEAD}) {
            CAPTURE(measure);
            CAPTURE(optimizer);
            p.optimizer = optimizer;
            const drr_register_result r = run(s, saturated, p);
            report("saturated", r, truth);
            CHECK(r.outcome == DRR_REGISTER_CONVERGED);
            CHECK(r.at_bound == 0u);
            CHECK(r.evaluations <= 3000);
            CHECK(std::isfinite(r.similarity));
            CHECK(r.similarity < right.similarity);
            CHECK(worst_error(r.pose, truth) < (measure == DRR_MEASURE_MUTUAL_INFORMATION ? 1.0 : 0.3));
        }
    }
}

TEST_CASE("Registration under bad conditions: radiographs of another CT end within budget, clearly worse" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION)) {
    Setup s;
    const std::vector<std::vector<float>> clean = s.radiographs(truth);
    // Another patient (box_patient, not a pose of the textured phantom), imaged by the same views
    // at the same pose in a context of its own, registered in the context of the first CT.
    Setup other(1, DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION, 32, box_patient(n));
    const std::vector<std::vector<float>> foreign = other.radiographs(truth);
    // How much lower the best similarity of another CT's radiographs stays than that of the right
    // CT's and than the other CT's in its own context (both best-neighbour). Measured
    // (best-neighbour, Nelder-Mead): NCC 0.827 / 0.825 against 1.000 (own 1.000); gradient
    // correlation 0.558 / 0.559 against 0.9999 (own 1.000); mutual information 0.994 / 0.988 against
    // 2.53 (own 1.97).
    const double margin[4] = {0.0, 0.1, 0.3, 0.5};
    for (int32_t measure : {DRR_MEASURE_NCC, DRR_MEASURE_GRADIENT_CORRELATION, DRR_MEASURE_MUTUAL_INFORMATION}) {
        drr_register_params p = params(measure, 3000);
        p.levels = 2;
        // Best-neighbour, the right CT's radiographs and the other CT's in its own context.
        const drr_register_result right = run(s, clean, p);
        const drr_register_result own = run(other, foreign, p);
        report("the right CT", right, truth);
        report("another CT in its own context", own, truth);
        for (int32_t optimizer : {DRR_OPTIMIZER_BEST_NEIGHBOUR, DRR_OPTIMIZER_NELDER_MEAD}) {
            CAPTURE(measure);
            CAPTURE(optimizer);
            p.optimizer = optimizer;
            p.max_evaluations = 3000;
            const drr_register_result r = run(s, foreign, p);
            const drr_register_result again = run(s, foreign, p);
            report("another CT", r, truth);
            // A terminal outcome (no clock: no time budget), not degenerate: the radiographs have
            // contrast. Which one depends on where the mismatch's cost peaks (gradient correlation
            // and Nelder-Mead end on rx's bound, the others converge inside), but not on the run.
            CHECK((r.outcome == DRR_REGISTER_CONVERGED || r.outcome == DRR_REGISTER_AT_BOUND ||
                   r.outcome == DRR_REGISTER_EVALUATION_BUDGET));
            CHECK(again.outcome == r.outcome);
            CHECK(std::memcmp(&again.pose, &r.pose, sizeof r.pose) == 0);
            CHECK(again.similarity == r.similarity);
            CHECK(again.evaluations == r.evaluations);
            CHECK(r.evaluations <= 3000);
            CHECK(std::isfinite(r.similarity));
            CHECK(r.similarity < right.similarity - margin[measure]);
            CHECK(r.similarity < own.similarity - margin[measure]);
            // The firmness probes run (NCC, gradient correlation), but what they call weak varies with
            // the measure and the optimizer (measured: tx and tz, sometimes ry or rx, or nothing), so
            // it is reported, not asserted.
            CHECK(r.probed == (measure != DRR_MEASURE_MUTUAL_INFORMATION));
            // A small budget binds here as on the right CT: the probes' 27 kept back, the rest spent.
            p.max_evaluations = 60;
            const drr_register_result cut = run(s, foreign, p);
            report("another CT, 60 evaluations", cut, truth);
            CHECK(cut.outcome == DRR_REGISTER_EVALUATION_BUDGET);
            CHECK(cut.evaluations <= 60);
            if (!p.firmness) CHECK(cut.evaluations == 60);
        }
    }
}

TEST_CASE("Registration under bad conditions: a start on a corner of the search space" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION)) {
    Setup s;
    const std::vector<std::vector<float>> clean = s.radiographs(truth);
    // The truth inside, 2.8 to 11.7 (degrees, mm) from the corners: converged on it (measured: at
    // most 0.02 off). Mutual information is left out: its cost has other peaks that far out
    // (measured: Nelder-Mead converges 9 off from either corner).
    // The truth 0.5 mm beyond the bounds of tx (above) and ty (below): ended on those two bounds
    // and no other, the other parameters near the truth (measured: at most 1.26 off, making up for
    // the 0.5 mm the bounds withhold).
    const drr_pose beyond = {truth.rx_deg, truth.ry_deg, truth.rz_deg, 4.5, -3.5, truth.tz_mm};
    const std::vector<std::vector<float>> outside = s.radiographs(beyond);
    const uint32_t tx_ty = (1u << 3) | (1u << 4);
    for (int32_t measure : {DRR_MEASURE_NCC, DRR_MEASURE_GRADIENT_CORRELATION})
        for (int32_t optimizer : {DRR_OPTIMIZER_BEST_NEIGHBOUR, DRR_OPTIMIZER_NELDER_MEAD})
            for (bool high : {false, true}) {
                CAPTURE(measure);
                CAPTURE(optimizer);
                CAPTURE(high);
                drr_register_params p = params(measure, 3000);
                p.optimizer = optimizer;
                p.levels = 2;
                const drr_register_result r = run(s, clean, p, corner_of(p.search, high));
                report(high ? "from the high corner" : "from the low corner", r, truth);
                CHECK(r.outcome == DRR_REGISTER_CONVERGED);
                CHECK(r.at_bound == 0u);
                CHECK(r.evaluations <= 3000);
                CHECK(worst_error(r.pose, truth) < 0.1);

                p.search.hi[3] = 4.0;
                p.search.lo[4] = -3.0;
                const drr_register_result b = run(s, outside, p, corner_of(p.search, high));
                report(high ? "beyond tx, ty, from the high corner" : "beyond tx, ty, from the low corner", b, beyond);
                CHECK(b.outcome == DRR_REGISTER_AT_BOUND);
                CHECK(b.at_bound == tx_ty);
                CHECK(b.evaluations <= 3000);
                CHECK(b.pose.tx_mm > 4.0 - p.final_step[3]);
                CHECK(b.pose.ty_mm < -3.0 + p.final_step[4]);
                CHECK(worst_error(b.pose, beyond, tx_ty) < 1.5);
            }
}

TEST_CASE("Registration refuses radiographs with NaN or infinite pixels, masked out or not" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION)) {
    Setup s;
    const std::vector<std::vector<float>> clean = s.radiographs(truth);
    std::vector<uint8_t> mask(clean[1].size(), 1);
    mask[100] = 0;
    const uint8_t *masks[2] = {nullptr, mask.data()};
    for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()})
        for (int32_t measure : {DRR_MEASURE_NCC, DRR_MEASURE_GRADIENT_CORRELATION, DRR_MEASURE_MUTUAL_INFORMATION})
            for (bool masked : {false, true}) {
                CAPTURE(measure);
                CAPTURE(masked);
                std::vector<std::vector<float>> images = clean;
                images[1][100] = bad;
                const float *radiographs[2] = {images[0].data(), images[1].data()};
                drr_register_params p = params(measure);
                if (masked) p.masks = masks;
                drr_register_result r;
                std::memset(&r, 0x5a, sizeof r);
                const drr_register_result before = r;
                CHECK(drr_register(s.mem.ctx, radiographs, &p, &identity, &r) == DRR_ERR_NOT_FINITE);
                CHECK(std::memcmp(&r, &before, sizeof r) == 0);
            }
}

TEST_CASE("Registration: fixed parameters are neither at a bound nor weak, and every probe is counted" *
          needs(DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION)) {
    Setup s;
    const drr_pose shifted = {0, 0, 0, 2.29, -1.71, 1.13};
    const std::vector<std::vector<float>> images = s.radiographs(shifted);
    drr_register_params p = params(DRR_MEASURE_NCC);
    for (int k = 0; k < 3; ++k) p.search.lo[k] = p.search.hi[k] = 0.0;  // rotations fixed
    const drr_register_result r = run(s, images, p);
    CHECK(r.outcome == DRR_REGISTER_CONVERGED);
    CHECK(r.at_bound == 0u);
    REQUIRE(r.probed == 1);
    CHECK((r.weak & 7u) == 0u);
    CHECK(r.drrs == 2 * r.evaluations);  // fewer probes than 27: only those made count
    for (int k = 3; k < 6; ++k) CHECK(pose_error(r.pose, shifted, k) < 0.1);
}

TEST_CASE(
    "Registration: the firmness probes respect the time budget, bounds must be renderable poses, the clock must tell "
    "the time" *
    needs(DRR_FEATURE_SIDDON | DRR_FEATURE_REGISTRATION)) {
    Setup s;
    const std::vector<std::vector<float>> images = s.radiographs(truth);
    // A clock that advances one second per reading, counted.
    struct Ticks {
        double now = 0;
        int reads = 0;
        static double read(void *self) {
            auto *t = static_cast<Ticks *>(self);
            ++t->reads;
            return t->now += 1.0;
        }
    };
    Ticks free_run;
    drr_register_params p = params(DRR_MEASURE_NCC);
    p.max_seconds = 1e9;
    p.clock = &Ticks::read;
    p.clock_user = &free_run;
    const drr_register_result unhurried = run(s, images, p);
    REQUIRE(unhurried.probed == 1);
    // Readings: the start, one per round, one before the probes, the end.
    const int rounds = free_run.reads - 3;
    Ticks tight;
    p.clock_user = &tight;
    p.max_seconds = rounds + 0.5;  // enough for the rounds, not for the probes after them
    const drr_register_result hurried = run(s, images, p);
    CHECK(hurried.outcome == DRR_REGISTER_CONVERGED);
    CHECK(hurried.probed == 0);
    CHECK(hurried.evaluations == unhurried.evaluations - 27);

    p = params(DRR_MEASURE_NCC);
    p.search.hi[3] = 1e7;  // beyond DRR_MAX_COORDINATE_MM
    const float *radiographs[2] = {images[0].data(), images[1].data()};
    drr_register_result r;
    CHECK(drr_register(s.mem.ctx, radiographs, &p, &identity, &r) == DRR_ERR_ARGUMENT);
    p = params(DRR_MEASURE_NCC);
    p.max_seconds = 1.0;
    p.clock = [](void *) { return std::numeric_limits<double>::quiet_NaN(); };
    CHECK(drr_register(s.mem.ctx, radiographs, &p, &identity, &r) == DRR_ERR_NOT_FINITE);
}
