// SPDX-License-Identifier: Apache-2.0
#pragma once
// Deterministic branching trees of tapered tubes: the pulmonary vessels. Internal to the phantom
// library.
#include <cstdint>
#include <functional>
#include <vector>

#include "phantom/tube.hpp"
#include "phantom/vec3.hpp"

namespace drr::phantom::detail {

struct TreeSpec {
    Vec3 root;                       // the hilum, mm
    std::vector<Vec3> primaries;     // directions of the first-generation branches (any length)
    double length = 40.0;            // first-generation branch length, mm
    double radius = 5.0;             // first-generation radius at the root, mm
    int generations = 4;             // first generation included; each branch forks in two
    std::uint64_t seed = 1;          // the same seed always gives the same tree
};

// Grows the tree described by `spec`. A branch is kept only if `inside` holds at its mid and end
// points (it is shortened up to three times to fit, then dropped with its subtree), so trees stay
// within the lungs. Returns the tubes, parents before children. Uses its own integer random
// generator, so the result is the same on every platform and standard library.
std::vector<Tube> grow_vessel_tree(const TreeSpec &spec, const std::function<bool(Vec3)> &inside);

}  // namespace drr::phantom::detail
