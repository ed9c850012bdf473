// SPDX-License-Identifier: Apache-2.0
// Both bounded searches (best-neighbour, Nelder-Mead) on functions with known minima: inside the
// box, beyond a bound, with undefined regions and fixed parameters; budgets are never exceeded
// and the path is deterministic.
#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "drr/registration/firmness.hpp"
#include "drr/registration/nelder_mead.hpp"
#include "drr/registration/optimizer.hpp"

using namespace drr;

namespace {

const PoseBounds box{{-5, -5, -5, -10, -10, -10}, {5, 5, 5, 10, 10, 10}};
const PoseSteps steps{{2, 2, 2, 4, 4, 4}, {0.01, 0.01, 0.01, 0.02, 0.02, 0.02}};
const double origin[6] = {0, 0, 0, 0, 0, 0};

// A tilted, coupled bowl with its minimum at `m` (scaled so that degrees and mm weigh alike).
struct Bowl {
    double m[6];
    int calls = 0;
    bool operator()(const double x[6], double *out) {
        ++calls;
        double c = 0;
        for (int k = 0; k < 6; ++k) {
            const double d = (x[k] - m[k]) / (k < 3 ? 1.0 : 2.0);
            c += d * d;
        }
        const double coupling = (x[0] - m[0]) * (x[4] - m[4]) * 0.2;
        *out = c + coupling;
        return true;
    }
};

const auto forever = [] { return true; };

enum class Which { best_neighbour, nelder_mead };
const Which both[] = {Which::best_neighbour, Which::nelder_mead};

using Cost = std::function<bool(const double *, double *)>;
using KeepGoing = std::function<bool()>;

SearchResult search(Which which, Cost cost, KeepGoing keep_going, const double *start, const PoseBounds &bounds,
                    int budget) {
    return which == Which::nelder_mead ? nelder_mead_search(cost, keep_going, start, bounds, steps, budget)
                                       : best_neighbour_search(cost, keep_going, start, bounds, steps, budget);
}

}  // namespace

TEST_CASE("Search: finds a minimum inside the box to its final steps, within the budget") {
    for (Which which : both) {
        CAPTURE(int(which));
        Bowl bowl{{1.3, -2.1, 0.4, 3.7, -6.2, 8.9}};
        const SearchResult r = search(which, std::ref(bowl), forever, origin, box, 2000);
        CHECK(r.stop == SearchStop::converged);
        CHECK(r.evaluations == bowl.calls);
        CHECK(r.evaluations <= 2000);
        for (int k = 0; k < 6; ++k) {
            CAPTURE(k);
            CHECK(std::abs(r.x[k] - bowl.m[k]) < 4 * steps.final[k]);
            CHECK_FALSE(r.at_bound[k]);
        }
    }
}

TEST_CASE("Search: a minimum beyond a bound ends on that bound and says so") {
    for (Which which : both) {
        CAPTURE(int(which));
        Bowl bowl{{0, 0, 7.5, 0, -14, 0}};
        const SearchResult r = search(which, std::ref(bowl), forever, origin, box, 2000);
        CHECK(r.stop == SearchStop::converged);
        // On it (best-neighbour), or closer than a final step (a simplex's shrunk vertex).
        CHECK(box.hi[2] - r.x[2] < steps.final[2]);
        CHECK(r.x[4] - box.lo[4] < steps.final[4]);
        if (which == Which::best_neighbour) CHECK(r.x[2] == box.hi[2]);
        CHECK(r.at_bound[2]);
        CHECK(r.at_bound[4]);
        CHECK_FALSE(r.at_bound[0]);
    }
}

TEST_CASE("Search: the evaluation budget is never exceeded and the path is the same every time") {
    for (Which which : both)
        for (int budget : {1, 2, 7, 13, 50}) {
            CAPTURE(int(which));
            CAPTURE(budget);
            Bowl first{{1.3, -2.1, 0.4, 3.7, -6.2, 8.9}}, second = first;
            const SearchResult a = search(which, std::ref(first), forever, origin, box, budget);
            const SearchResult b = search(which, std::ref(second), forever, origin, box, budget);
            CHECK(first.calls == budget);
            CHECK(a.evaluations == first.calls);
            CHECK(a.stop == SearchStop::evaluation_budget);
            for (int k = 0; k < 6; ++k) CHECK(a.x[k] == b.x[k]);
            CHECK(a.cost == b.cost);
            // The best pose evaluated is the one returned.
            Bowl check = first;
            double at_x;
            check(a.x, &at_x);
            CHECK(at_x == a.cost);
        }
}

TEST_CASE("Search: the caller's stop check ends it between rounds") {
    Bowl bowl{{1.3, -2.1, 0.4, 3.7, -6.2, 8.9}};
    int rounds = 0;
    const SearchResult r = search(Which::best_neighbour, std::ref(bowl), [&rounds] { return ++rounds <= 3; }, origin,
                                  box, 2000);
    CHECK(r.stop == SearchStop::stopped);
    CHECK(r.evaluations <= 1 + 3 * 12);
    // Nelder-Mead: the first simplex (7 points), then at most reflection, contraction and a
    // shrink of 6 per iteration.
    Bowl simplex{{1.3, -2.1, 0.4, 3.7, -6.2, 8.9}};
    int iterations = 0;
    const SearchResult n = search(Which::nelder_mead, std::ref(simplex), [&iterations] { return ++iterations <= 3; },
                                  origin, box, 2000);
    CHECK(n.stop == SearchStop::stopped);
    CHECK(iterations == 4);
    CHECK(n.evaluations <= 7 + 3 * (2 + 6));
}

TEST_CASE("Search: undefined points never win, an undefined start is reported") {
    for (Which which : both) {
        CAPTURE(int(which));
        Bowl bowl{{1.3, -2.1, 0.4, 3.7, -6.2, 8.9}};
        // Undefined where tx > 2: the search must stay at tx <= 2 and still settle the others.
        const auto partly = [&bowl](const double x[6], double *out) { return x[3] <= 2.0 && bowl(x, out); };
        const SearchResult r = search(which, partly, forever, origin, box, 4000);
        CHECK(r.stop == SearchStop::converged);
        CHECK(r.x[3] <= 2.0);
        CHECK(std::abs(r.x[5] - 8.9) < 0.1);
        const auto nowhere = [](const double *, double *) { return false; };
        const SearchResult none = search(which, nowhere, forever, origin, box, 100);
        CHECK(none.stop == SearchStop::undefined_start);
        CHECK(none.evaluations == 1);
    }
}

TEST_CASE("Search: a start on the bound of a box narrower than the first step still searches that parameter") {
    for (Which which : both) {
        CAPTURE(int(which));
        PoseBounds narrow = box;
        narrow.lo[0] = 0.0;
        narrow.hi[0] = 1.5;  // below the first step of 2
        Bowl bowl{{1.37, -2.1, 0.4, 3.7, -6.2, 8.9}};
        const SearchResult r = search(which, std::ref(bowl), forever, origin, narrow, 4000);
        CHECK(r.stop == SearchStop::converged);
        CHECK(std::abs(r.x[0] - 1.37) < 4 * steps.final[0]);
        CHECK_FALSE(r.at_bound[0]);
    }
}

TEST_CASE("Search: fixed parameters (lo == hi) stay where they were put, and are not at a bound") {
    for (Which which : both) {
        CAPTURE(int(which));
        PoseBounds fixed = box;
        fixed.lo[1] = fixed.hi[1] = 0.5;
        fixed.lo[3] = fixed.hi[3] = -1.0;
        Bowl bowl{{1.3, -2.1, 0.4, 3.7, -6.2, 8.9}};
        const SearchResult r = search(which, std::ref(bowl), forever, origin, fixed, 4000);
        CHECK(r.stop == SearchStop::converged);
        CHECK(r.x[1] == 0.5);
        CHECK(r.x[3] == -1.0);
        CHECK_FALSE(r.at_bound[1]);
        CHECK_FALSE(r.at_bound[3]);
        CHECK(std::abs(r.x[5] - 8.9) < 0.1);
        // Nothing free: the start is the answer, after one evaluation.
        PoseBounds none;
        for (int k = 0; k < 6; ++k) none.lo[k] = none.hi[k] = 0.25;
        const SearchResult still = search(which, std::ref(bowl), forever, origin, none, 100);
        CHECK(still.stop == SearchStop::converged);
        CHECK(still.evaluations == 1);
        for (int k = 0; k < 6; ++k) CHECK(still.x[k] == 0.25);
    }
}

TEST_CASE("Firmness: a known Hessian, a flat cost, and fixed parameters") {
    // cost = 1/2 x^T H x, tx and tz coupled so that (1, -1) / sqrt 2 is flat.
    double h[6][6] = {};
    for (int k = 0; k < 6; ++k) h[k][k] = 0.02;
    h[3][3] = h[5][5] = h[3][5] = h[5][3] = 0.01;
    const auto quadratic = [&h](const double *x, double *c) {
        double sum = 0;
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 6; ++j) sum += 0.5 * x[i] * h[i][j] * x[j];
        *c = sum;
        return true;
    };
    const double step[6] = {0.5, 0.5, 0.5, 1, 1, 1}, mm[6] = {1, 1, 1, 1, 1, 1};
    const Firmness f = measure_firmness(quadratic, origin, 0.0, box, step, mm);
    CHECK(f.evaluations == firmness_evaluations);
    for (int k = 0; k < 6; ++k) CHECK(f.diagonal[k] == doctest::Approx(h[k][k]).epsilon(1e-9));
    CHECK(f.weakest < 1e-12);
    CHECK(f.weak == ((1u << 3) | (1u << 5)));
    CHECK(std::abs(std::abs(f.weakest_direction[3]) - std::sqrt(0.5)) < 1e-9);
    CHECK(f.weakest_direction[3] * f.weakest_direction[5] < 0.0);

    // A flat cost holds nothing: every free parameter is weak.
    const auto flat = [](const double *, double *c) {
        *c = 1.0;
        return true;
    };
    CHECK(measure_firmness(flat, origin, 1.0, box, step, mm).weak == 63u);

    // Fixed parameters (lo == hi) are not probed and never weak; the others are measured as before.
    PoseBounds fixed = box;
    fixed.lo[0] = fixed.hi[0] = 0.0;
    fixed.lo[4] = fixed.hi[4] = 0.0;
    const Firmness g = measure_firmness(quadratic, origin, 0.0, fixed, step, mm);
    CHECK(g.evaluations == 2 * 4 + 4 * 3 / 2);
    CHECK(g.weak == ((1u << 3) | (1u << 5)));
    CHECK(g.diagonal[0] == 0.0);
    CHECK(g.diagonal[2] == doctest::Approx(0.02).epsilon(1e-9));
    CHECK(measure_firmness(flat, origin, 1.0, fixed, step, mm).weak == (63u & ~((1u << 0) | (1u << 4))));
}
