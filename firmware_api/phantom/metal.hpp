// SPDX-License-Identifier: Apache-2.0
#pragma once
// The metal phantom: the synthetic chest (torso.hpp) with metal in it, in int16 HU. Metal is
// what a clinic's CTs have and our chest has not: objects of 3000 HU and more, tens of times as
// attenuating as water, whose line integrals dwarf the anatomy's and whose edges are sharp.
//
// CT frame (mm) as the torso's (x lateral, + = patient left; y longitudinal, + = head; z AP,
// + = anterior). Inserts, painted over the chest with partial volume (a voxel holds
// f * metal + (1 - f) * chest, f from 8^3 sub-samples), then rounded and clamped to int16:
//   spinal fixation, titanium (+7500 HU; titanium reads some +6000..+8000 on an extended scale):
//     two rods, radius 3, along y from y = -30 to y = 100 at x = +-25, z = -77 (behind the
//     laminae, either side of the spinous processes), rounded ends;
//     ten pedicle screws, radius 2.5, from the rods at y = 87, 61, 35, 9, -17 (vertebra centres)
//     to (x = +-9, z = -33) inside the vertebral bodies;
//   one steel marker, a sphere of diameter 6 at (-61, 41, 31) in the right lung, nominal
//     +40000 HU (iron is some 40 times as attenuating as water at diagnostic energies), which
//     int16 cannot hold: clipped at +32767 as a scanner clips it.
// Everything outside the inserts' reach is the torso's voxel, bit for bit. Noise is separate
// (ct_noise.hpp): drr-phantom --kind metal adds it.
#include <array>
#include <vector>

#include "phantom/ct_volume.hpp"

namespace drr::phantom {

// One insert: a capsule from a to b (a sphere when a == b) of the given radius and nominal HU.
struct MetalInsert {
    const char *name;
    std::array<double, 3> a_mm, b_mm;
    double radius_mm;
    double hu;
};

// The inserts tabled above, in the order they are painted (rods, screws, marker).
const std::vector<MetalInsert> &metal_inserts();

// make_torso(dims, spacing_mm) with the inserts painted in. Same grid, checks and exceptions as
// make_torso.
ct::Volume make_metal_phantom(std::array<int, 3> dims, std::array<double, 3> spacing_mm);

}  // namespace drr::phantom
