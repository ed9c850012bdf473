// SPDX-License-Identifier: Apache-2.0
#pragma once
// The other bounded, deterministic search drr_register() offers: the Nelder-Mead downhill simplex
// over the free pose parameters (those with lo < hi), with the dimension-adapted coefficients of
// Gao and Han (2012): reflection 1, expansion 1 + 2/n, contraction 3/4 - 1/(2n), shrink 1 - 1/n
// (the classic 1, 2, 1/2, 1/2 stall in six dimensions). The first simplex is the start and one
// initial step along each free parameter (up, or down where that reaches farther into the box);
// every trial point is clamped into the box. It has converged when every vertex lies within its
// final step of the best one along every parameter, the second time (it restarts once);
// it stops earlier when the evaluation budget is spent or the caller's stop check (asked before
// every iteration) says so. The result is the best pose evaluated.
#include <cmath>
#include <utility>

#include "drr/registration/optimizer.hpp"

namespace drr {

// As best_neighbour_search(): cost(x, &c) -> bool (false: undefined, never wins), keep_going()
// -> bool, `start` clamped into the box, steps > 0 with final <= initial, max_evaluations >= 1.
template <typename Cost, typename KeepGoing>
SearchResult nelder_mead_search(Cost cost, KeepGoing keep_going, const double start[pose_parameters],
                                const PoseBounds &box, const PoseSteps &steps, int max_evaluations) {
    SearchResult r;
    int free_parameter[pose_parameters], n = 0;
    for (int k = 0; k < pose_parameters; ++k)
        if (box.lo[k] < box.hi[k]) free_parameter[n++] = k;
    double vertex[pose_parameters + 1][pose_parameters], value[pose_parameters + 1];
    for (int k = 0; k < pose_parameters; ++k) r.x[k] = vertex[0][k] = clamp_to(box, k, start[k]);
    r.evaluations = 1;
    if (!cost(r.x, &r.cost)) {
        r.stop = SearchStop::undefined_start;
        mark_bounds(box, steps, &r);
        return r;
    }
    value[0] = r.cost;
    // One evaluation, counted, its undefined cost taken as +infinity; the best kept in r. False
    // when the budget is spent (nothing evaluated).
    const auto evaluate = [&](const double x[pose_parameters], double *c) {
        if (r.evaluations >= max_evaluations) return false;
        ++r.evaluations;
        if (!cost(x, c)) *c = HUGE_VAL;
        if (*c < r.cost) {
            r.cost = *c;
            for (int k = 0; k < pose_parameters; ++k) r.x[k] = x[k];
        }
        return true;
    };
    // The simplex about vertex[0]: one initial step along each free parameter, up, or where the
    // box stops that short, the farther of up and down (a start on a bound of a box narrower
    // than the step still gets a vertex inside it, else the parameter would stay put). False
    // when the budget ran out.
    const auto build_simplex = [&] {
        for (int j = 0; j < n; ++j) {
            const int k = free_parameter[j];
            for (int i = 0; i < pose_parameters; ++i) vertex[j + 1][i] = vertex[0][i];
            const double up = vertex[0][k] + steps.initial[k];
            if (up <= box.hi[k]) {
                vertex[j + 1][k] = up;
            } else {
                const double down = clamp_to(box, k, vertex[0][k] - steps.initial[k]);
                vertex[j + 1][k] = box.hi[k] - vertex[0][k] >= vertex[0][k] - down ? box.hi[k] : down;
            }
            if (!evaluate(vertex[j + 1], &value[j + 1])) return false;
        }
        return true;
    };
    r.stop = SearchStop::evaluation_budget;
    if (!build_simplex()) {
        mark_bounds(box, steps, &r);
        return r;
    }
    // A simplex can collapse before it reaches the minimum (in a narrow valley, on noise): once
    // converged it starts again, once, from its best vertex at full size, and only the second
    // convergence counts.
    int restarts = 1;
    // Below two dimensions the adapted coefficients degenerate (shrink 0): the classic ones there.
    const double dims = n > 2 ? double(n) : 2.0;
    const double expansion = 1.0 + 2.0 / dims, contraction = 0.75 - 0.5 / dims, shrink = 1.0 - 1.0 / dims;
    for (;;) {
        // Vertices by cost, best first; ties keep their order (insertion sort: n + 1 <= 7).
        for (int i = 1; i <= n; ++i)
            for (int j = i; j > 0 && value[j] < value[j - 1]; --j) {
                for (int k = 0; k < pose_parameters; ++k) std::swap(vertex[j][k], vertex[j - 1][k]);
                std::swap(value[j], value[j - 1]);
            }
        bool small = true;
        for (int i = 1; i <= n && small; ++i)
            for (int j = 0; j < n; ++j) {
                const int k = free_parameter[j];
                if (std::fabs(vertex[i][k] - vertex[0][k]) >= steps.final[k]) small = false;
            }
        if (small && restarts > 0) {
            --restarts;
            for (int k = 0; k < pose_parameters; ++k) vertex[0][k] = r.x[k];
            value[0] = r.cost;
            if (!build_simplex()) break;
            continue;
        }
        if (small) {
            r.stop = SearchStop::converged;
            break;
        }
        if (!keep_going()) {
            r.stop = SearchStop::stopped;
            break;
        }
        // Trial points on the line from the worst vertex through the centroid of the others:
        // centroid + t (centroid - worst), clamped.
        double centroid[pose_parameters];
        for (int k = 0; k < pose_parameters; ++k) {
            double sum = 0.0;
            for (int i = 0; i < n; ++i) sum += vertex[i][k];
            centroid[k] = sum / double(n);
        }
        const auto along = [&](double t, double *x) {
            for (int k = 0; k < pose_parameters; ++k)
                x[k] = clamp_to(box, k, centroid[k] + t * (centroid[k] - vertex[n][k]));
        };
        const auto replace_worst = [&](const double *x, double c) {
            for (int k = 0; k < pose_parameters; ++k) vertex[n][k] = x[k];
            value[n] = c;
        };
        double reflected[pose_parameters], reflected_value;
        along(1.0, reflected);
        if (!evaluate(reflected, &reflected_value)) break;
        if (reflected_value < value[0]) {
            double expanded[pose_parameters], expanded_value;
            along(expansion, expanded);
            if (!evaluate(expanded, &expanded_value)) break;
            if (expanded_value < reflected_value)
                replace_worst(expanded, expanded_value);
            else
                replace_worst(reflected, reflected_value);
            continue;
        }
        if (reflected_value < value[n - 1]) {
            replace_worst(reflected, reflected_value);
            continue;
        }
        // Contract: outside (towards the reflected point) when it beat the worst, else inside.
        const bool outside = reflected_value < value[n];
        double contracted[pose_parameters], contracted_value;
        along(outside ? contraction : -contraction, contracted);
        if (!evaluate(contracted, &contracted_value)) break;
        if (contracted_value < (outside ? reflected_value : value[n]) ||
            (outside && contracted_value == reflected_value)) {
            replace_worst(contracted, contracted_value);
            continue;
        }
        // Shrink every vertex towards the best (inside the box: both ends are).
        bool spent = false;
        for (int i = 1; i <= n && !spent; ++i) {
            for (int k = 0; k < pose_parameters; ++k)
                vertex[i][k] = vertex[0][k] + shrink * (vertex[i][k] - vertex[0][k]);
            spent = !evaluate(vertex[i], &value[i]);
        }
        if (spent) break;
    }
    mark_bounds(box, steps, &r);
    return r;
}

}  // namespace drr
