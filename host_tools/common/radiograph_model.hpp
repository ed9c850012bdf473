// SPDX-License-Identifier: Apache-2.0
#pragma once
// Radiographs simulated from DRRs, for the registration benchmarks: what a detector makes of the
// line integrals the truth pose gives.
#include <random>
#include <vector>

namespace drr::tools {

// A radiograph of line integrals `p` (cols x rows) as a detector gives it: relative intensity
// exp(-p) times a smooth gain field plus smooth scatter, Poisson counts of `photons` per
// unattenuated pixel, and the detector's log signal in its own units (1000 per unit of line
// integral, offset 50).
std::vector<float> simulate_radiograph(const std::vector<float> &p, int cols, int rows, double photons,
                                       std::mt19937_64 &random);

}  // namespace drr::tools
