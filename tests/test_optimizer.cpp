// The bounded best-neighbour search on functions with known minima: inside the box, beyond a
// bound, with undefined regions; budgets are never exceeded and the path is deterministic.
#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "core/firmness.hpp"
#include "core/optimizer.hpp"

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

}  // namespace

TEST_CASE("Search: finds a minimum inside the box to its final steps, within the budget") {
    Bowl bowl{{1.3, -2.1, 0.4, 3.7, -6.2, 8.9}};
    const SearchResult r = best_neighbour_search(std::ref(bowl), forever, origin, box, steps, 2000);
    CHECK(r.stop == SearchStop::converged);
    CHECK(r.evaluations == bowl.calls);
    CHECK(r.evaluations <= 2000);
    for (int k = 0; k < 6; ++k) {
        CAPTURE(k);
        CHECK(std::abs(r.x[k] - bowl.m[k]) < 4 * steps.final[k]);
        CHECK_FALSE(r.at_bound[k]);
    }
}

TEST_CASE("Search: a minimum beyond a bound ends on that bound and says so") {
    Bowl bowl{{0, 0, 7.5, 0, -14, 0}};
    const SearchResult r = best_neighbour_search(std::ref(bowl), forever, origin, box, steps, 2000);
    CHECK(r.stop == SearchStop::converged);
    CHECK(r.x[2] == box.hi[2]);
    CHECK(r.x[4] == box.lo[4]);
    CHECK(r.at_bound[2]);
    CHECK(r.at_bound[4]);
    CHECK_FALSE(r.at_bound[0]);
}

TEST_CASE("Search: the evaluation budget is never exceeded and the path is the same every time") {
    for (int budget : {1, 2, 7, 13, 50}) {
        CAPTURE(budget);
        Bowl first{{1.3, -2.1, 0.4, 3.7, -6.2, 8.9}}, second = first;
        const SearchResult a = best_neighbour_search(std::ref(first), forever, origin, box, steps, budget);
        const SearchResult b = best_neighbour_search(std::ref(second), forever, origin, box, steps, budget);
        CHECK(first.calls <= budget);
        CHECK(a.evaluations == first.calls);
        CHECK(a.stop == SearchStop::evaluation_budget);
        for (int k = 0; k < 6; ++k) CHECK(a.x[k] == b.x[k]);
        CHECK(a.cost == b.cost);
    }
}

TEST_CASE("Search: the caller's stop check ends it between rounds") {
    Bowl bowl{{1.3, -2.1, 0.4, 3.7, -6.2, 8.9}};
    int rounds = 0;
    const SearchResult r = best_neighbour_search(
        std::ref(bowl), [&rounds] { return ++rounds <= 3; }, origin, box, steps, 2000);
    CHECK(r.stop == SearchStop::stopped);
    CHECK(r.evaluations <= 1 + 3 * 12);
}

TEST_CASE("Search: undefined points never win, an undefined start is reported") {
    Bowl bowl{{1.3, -2.1, 0.4, 3.7, -6.2, 8.9}};
    // Undefined where tx > 2: the search must stay at tx <= 2 and still settle the others.
    const auto partly = [&bowl](const double x[6], double *out) { return x[3] <= 2.0 && bowl(x, out); };
    const SearchResult r = best_neighbour_search(partly, forever, origin, box, steps, 4000);
    CHECK(r.stop == SearchStop::converged);
    CHECK(r.x[3] <= 2.0);
    CHECK(std::abs(r.x[5] - 8.9) < 0.1);
    const auto nowhere = [](const double *, double *) { return false; };
    const SearchResult none = best_neighbour_search(nowhere, forever, origin, box, steps, 100);
    CHECK(none.stop == SearchStop::undefined_start);
    CHECK(none.evaluations == 1);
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
