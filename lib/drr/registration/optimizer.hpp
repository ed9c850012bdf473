// SPDX-License-Identifier: Apache-2.0
#pragma once
// A bounded, deterministic search over the six pose parameters: best-neighbour hill climbing with
// step halving. Each round tries one step up and one down along every parameter, moves to the
// best of them if it improves the cost, and halves every step when none does; it stops when the
// steps fall below their final sizes (converged), when the evaluation budget is spent, or when the
// caller's stop check says so (a wall-time budget, measured with the caller's clock). Every
// evaluation is counted, so a call never costs more than its budget; the order of evaluations
// depends on nothing but the inputs.
// Why this search: its cost is known in advance (at most 12 evaluations a round, rounds bounded by
// the budget), it needs no derivatives (DRR similarity is noisy at the voxel scale), and the
// parameter steps give the scaling between mm and degrees directly.
#include <cmath>

namespace drr {

inline constexpr int pose_parameters = 6;  // rx, ry, rz (degrees), tx, ty, tz (mm)

struct PoseBounds {
    double lo[pose_parameters];
    double hi[pose_parameters];
};

// Per parameter, in its own units: the first step and the step below which it is done.
struct PoseSteps {
    double initial[pose_parameters];
    double final[pose_parameters];
};

enum class SearchStop { converged, evaluation_budget, stopped, undefined_start };

struct SearchResult {
    double x[pose_parameters];
    double cost;
    int evaluations;
    SearchStop stop;
    bool at_bound[pose_parameters];  // the parameter ended within a final step of a bound (never a fixed one)
};

inline double clamp_to(const PoseBounds &box, int k, double x) { return std::fmin(box.hi[k], std::fmax(box.lo[k], x)); }

// Sets r->at_bound from r->x: within a final step of a bound, closer than the search resolves
// (a simplex's best vertex may be a shrunk one, a hair inside the bound it pressed against). A
// parameter the caller fixed (lo == hi) is where it was told to be, not stopped by a bound.
inline void mark_bounds(const PoseBounds &box, const PoseSteps &steps, SearchResult *r) {
    for (int k = 0; k < pose_parameters; ++k)
        r->at_bound[k] = box.lo[k] < box.hi[k] &&
                         (r->x[k] < box.lo[k] + steps.final[k] || r->x[k] > box.hi[k] - steps.final[k]);
}

// cost(const double x[6], double *out) -> bool: false when the cost is undefined there (such
// points never win). keep_going() -> bool is asked before every round. `start` is clamped into
// the box. Steps must be > 0 and final <= initial; max_evaluations >= 1.
template <typename Cost, typename KeepGoing>
SearchResult best_neighbour_search(Cost cost, KeepGoing keep_going, const double start[pose_parameters],
                                   const PoseBounds &box, const PoseSteps &steps, int max_evaluations) {
    SearchResult r;
    double step[pose_parameters];
    for (int k = 0; k < pose_parameters; ++k) {
        r.x[k] = clamp_to(box, k, start[k]);
        step[k] = steps.initial[k];
    }
    r.evaluations = 1;
    if (!cost(r.x, &r.cost)) {
        r.stop = SearchStop::undefined_start;
    } else {
        r.stop = SearchStop::converged;
        // Each round halves the steps or moves to a strictly lower cost; the budget bounds both.
        for (;;) {
            bool done = true;
            for (int k = 0; k < pose_parameters; ++k) done = done && step[k] < steps.final[k];
            if (done) break;
            if (!keep_going()) {
                r.stop = SearchStop::stopped;
                break;
            }
            double best[pose_parameters], best_cost = r.cost;
            for (int i = 0; i < pose_parameters; ++i) best[i] = r.x[i];
            bool moved = false, spent = false;
            for (int k = 0; k < pose_parameters && !spent; ++k)
                for (int sign = -1; sign <= 1; sign += 2) {
                    double y[pose_parameters];
                    for (int i = 0; i < pose_parameters; ++i) y[i] = r.x[i];
                    y[k] = clamp_to(box, k, r.x[k] + sign * step[k]);
                    if (y[k] == r.x[k]) continue;  // on the bound already
                    if (r.evaluations >= max_evaluations) {
                        spent = true;
                        break;
                    }
                    ++r.evaluations;
                    double c;
                    if (cost(y, &c) && c < best_cost) {
                        best_cost = c;
                        for (int i = 0; i < pose_parameters; ++i) best[i] = y[i];
                        moved = true;
                    }
                }
            if (moved) {
                for (int i = 0; i < pose_parameters; ++i) r.x[i] = best[i];
                r.cost = best_cost;
            } else if (!spent) {
                for (int k = 0; k < pose_parameters; ++k) step[k] *= 0.5;
            }
            if (spent) {
                r.stop = SearchStop::evaluation_budget;
                break;
            }
        }
    }
    mark_bounds(box, steps, &r);
    return r;
}

}  // namespace drr
