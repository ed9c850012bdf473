// The bounded best-neighbour search on functions with known minima: inside the box, beyond a
// bound, with undefined regions; budgets are never exceeded and the path is deterministic.
#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <vector>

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
