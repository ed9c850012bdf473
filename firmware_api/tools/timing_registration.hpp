// SPDX-License-Identifier: Apache-2.0
#pragma once
// drr-timing's registrations: a known truth pose, starts offset from it, the tools' registration
// parameters, and how many registrations found the truth.
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "drr/drr.h"
#include "timing_scene.hpp"

namespace drr::timing {

// The truth, as fractions of the search space's half-widths about its middle: for the default
// scene (+-5 deg, +-10 mm) the pose of tests/test_register.cpp, off the search's step lattice.
drr_pose truth_pose(const drr_search_space &search);

// Start r: the truth moved 0.23-0.37 half-widths along every parameter (1.15-1.85 deg,
// 2.3-3.7 mm in the default scene), with signs from a cycle of 8 patterns.
drr_pose start_pose(const drr_search_space &search, int r);

// Gradient correlation over the scene's views with `method`, best-neighbour, 3 levels, steps from
// 2 deg / 4 mm down to 0.05 deg / 0.1 mm, firmness measured, at most 1000 evaluations: the host
// tools' defaults (host_tools/common/register_setup.cpp).
drr_register_params register_params(const TimingScene &scene, int32_t method);

struct RegistrationSummary {
    int calls = 0, found = 0;  // found: every parameter within success_deg / success_mm of the truth
    double worst_deg = 0.0, worst_mm = 0.0;
    std::int64_t median_evaluations = 0, max_evaluations = 0;
};

// Of n >= 1 results against `truth`; `scratch` holds n values.
RegistrationSummary summarize_registrations(const drr_register_result *results, std::size_t n, const drr_pose &truth,
                                            std::int64_t *scratch);

void print_registration_line(std::FILE *to, const RegistrationSummary &s);

}  // namespace drr::timing
