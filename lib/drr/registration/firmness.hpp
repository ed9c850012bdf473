// SPDX-License-Identifier: Apache-2.0
#pragma once
// How firmly the radiographs hold the pose a registration found: the cost's Hessian there, by
// finite differences, in mm of the displacement of a typical tissue point (rotations converted
// at a radius), and its eigen-decomposition. A direction of small curvature is one the views
// cannot see: with one view, the translation along its beam (a mix of parameters when the beam
// is oblique). Fixed-size Eigen types only: nothing is allocated.
#include <cmath>
#include <cstdint>

#include <Eigen/Eigenvalues>

#include "drr/registration/optimizer.hpp"

namespace drr {

// Evaluations measure_firmness() makes at most: two per parameter and one per pair.
inline constexpr int firmness_evaluations = 2 * pose_parameters + pose_parameters * (pose_parameters - 1) / 2;

// A direction whose curvature is below this fraction of the largest is weakly constrained: the
// pose is known at least 5 times less precisely along it than along the firmest direction (an
// uncertainty goes as one over the square root of the curvature). Measured on two oblique views,
// the rotation about their common gantry axis is held 0.075 as firmly (not weak); with one view
// the translation along its beam 0.02-0.03 (weak).
inline constexpr double weak_fraction = 1.0 / 25.0;
// A parameter is named weak when its share of such a direction (unit vector) is at least this.
inline constexpr double weak_component = 0.3;

struct Firmness {
    double diagonal[pose_parameters];           // curvature along each parameter, per mm^2
    double weakest;                             // smallest curvature over all directions, per mm^2 (>= 0)
    double weakest_direction[pose_parameters];  // its unit direction, in mm (rotations at the radius)
    std::uint32_t weak;                         // bit k: parameter k takes part in a weak direction
    int evaluations;                            // of the cost, as made
};

// x0 with cost f0 (lower is better), probes `step` away along each parameter (the other way at a
// bound), mm_per_unit[k] the displacement one unit of parameter k gives a typical tissue point.
// A probe without a defined cost makes that parameter's curvature 0 (weak). Parameters the box
// fixes (lo == hi) are not probed, not weak, and take no part in the directions; when no free
// parameter is held at all (a flat cost), every free one is weak.
template <typename Cost>
Firmness measure_firmness(Cost &cost, const double x0[pose_parameters], double f0, const PoseBounds &box,
                          const double step[pose_parameters], const double mm_per_unit[pose_parameters]) {
    using Matrix6 = Eigen::Matrix<double, pose_parameters, pose_parameters>;
    // Per parameter: the primary offset (+step, or -step against the upper bound) and the second
    // one (the other side, or twice the primary against both bounds), both clamped into the box.
    double first[pose_parameters], second[pose_parameters], f_first[pose_parameters], f_second[pose_parameters];
    bool defined[pose_parameters], free[pose_parameters];
    int evaluations = 0;
    const auto at = [&](int k, double offset, int j, double offset_j, double *c) {
        ++evaluations;
        double x[pose_parameters];
        for (int i = 0; i < pose_parameters; ++i) x[i] = x0[i];
        x[k] += offset;
        if (j >= 0) x[j] += offset_j;
        return cost(x, c);
    };
    for (int k = 0; k < pose_parameters; ++k) {
        free[k] = box.lo[k] < box.hi[k];
        defined[k] = false;
        if (!free[k]) continue;
        first[k] = x0[k] + step[k] <= box.hi[k] ? step[k] : -step[k];
        second[k] = x0[k] - first[k] >= box.lo[k] && x0[k] - first[k] <= box.hi[k] ? -first[k] : 2.0 * first[k];
        if (x0[k] + second[k] > box.hi[k] || x0[k] + second[k] < box.lo[k] || x0[k] + first[k] < box.lo[k])
            first[k] = second[k] = 0.0;  // the box is narrower than the probes: nothing to measure
        const bool a = first[k] != 0.0 && at(k, first[k], -1, 0.0, &f_first[k]);
        const bool b = first[k] != 0.0 && at(k, second[k], -1, 0.0, &f_second[k]);
        defined[k] = a && b;
    }
    Matrix6 h = Matrix6::Zero();
    for (int k = 0; k < pose_parameters; ++k) {
        if (!defined[k]) continue;
        // The second derivative of the parabola through (0, f0), (first, f_first), (second, f_second).
        const double a = first[k], b = second[k], fa = f_first[k] - f0, fb = f_second[k] - f0;
        h(k, k) = 2.0 * (fa * b - fb * a) / (a * b * (a - b));
    }
    for (int k = 0; k < pose_parameters; ++k)
        for (int j = k + 1; j < pose_parameters; ++j) {
            double f_both = 0.0;
            const bool ok = defined[k] && defined[j] && at(k, first[k], j, first[j], &f_both);
            if (!ok) continue;
            h(k, j) = h(j, k) = (f_both - f_first[k] - f_first[j] + f0) / (first[k] * first[j]);
        }
    // In mm: H_mm = D^-1 H D^-1 with D the mm per unit.
    for (int k = 0; k < pose_parameters; ++k)
        for (int j = 0; j < pose_parameters; ++j) h(k, j) /= mm_per_unit[k] * mm_per_unit[j];

    Firmness out{};
    out.evaluations = evaluations;
    double firmest_diagonal = 0.0;
    for (int k = 0; k < pose_parameters; ++k) {
        out.diagonal[k] = defined[k] ? std::fmax(0.0, h(k, k)) : 0.0;
        firmest_diagonal = std::fmax(firmest_diagonal, out.diagonal[k]);
    }
    // A fixed parameter stands apart, as firm as the firmest free one: it is never the weakest.
    for (int k = 0; k < pose_parameters; ++k)
        if (!free[k]) h(k, k) = firmest_diagonal;
    const Eigen::SelfAdjointEigenSolver<Matrix6> eigen(h);
    const auto &values = eigen.eigenvalues();  // ascending
    const double largest = values(pose_parameters - 1);
    out.weakest = std::fmax(0.0, values(0));
    for (int k = 0; k < pose_parameters; ++k) out.weakest_direction[k] = eigen.eigenvectors()(k, 0);
    for (int i = 0; i < pose_parameters; ++i) {
        if (largest > 0.0 && !(values(i) < weak_fraction * largest)) continue;
        for (int k = 0; k < pose_parameters; ++k)
            if (free[k] && (!(largest > 0.0) || std::abs(eigen.eigenvectors()(k, i)) >= weak_component))
                out.weak |= 1u << k;
    }
    for (int k = 0; k < pose_parameters; ++k)
        if (free[k] && !defined[k]) out.weak |= 1u << k;
    return out;
}

}  // namespace drr
