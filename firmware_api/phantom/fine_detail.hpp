// SPDX-License-Identifier: Apache-2.0
#pragma once
// The detail phantom: high-contrast small detail in water, in int16 HU, at a finer voxel than the
// chest (1 mm by default). Thin plates seen edge-on make lines one voxel wide in the DRR, small
// spheres make spots a few pixels across: the detail a light slab's sampling blurs first.
//
// CT frame (mm), axes as the torso's (x lateral, y longitudinal, z AP), centred on (0, 0, 0) by
// default:
//   outside air                                                           -1000
//   water cylinder: axis along y, radius 100, y [-110, 110)                  0  (partial volume
//                   at its curved surface, flat ends on voxel boundaries)
//   plates (a voxel belongs iff its centre is inside; "t vox" = t voxel layers thick):
//     sagittal  x [-50, -50 + 1 vox)  y [-60, 60)  z [0, 60)          +1500  AP edge-on, lateral face-on
//     coronal   z [70, 70 + 2 vox)    x [-40, 20)  y [-60, 60)        +1000  lateral edge-on, AP face-on
//     axial     y [80, 80 + 1 vox)    x [-60, 60)  z [-60, 60)        +2000  edge-on in AP and lateral
//     line pair x [20, 20 + 1 vox) and [20 + 3 vox, 20 + 4 vox)
//               y [-100, -70)  z [-40, 40)                            +2000  two 1-voxel plates, 2 voxels apart
//   spheres, diameters 2, 3, 4, 5, 6 mm at y = -40, -20, 0, 20, 40:
//     at x = 40, z = -30                                              +2000  (dense beads)
//     at x = -60, z = -60                                             +1000  (bone-like)
//   (partial volume: a voxel holds f * HU + (1 - f) * water, f from 8^3 sub-samples)
// No two objects overlap, and no AP or lateral ray through a sphere crosses a plate.
#include <array>

#include "phantom/ct_volume.hpp"

namespace drr::phantom {

struct DetailSphere {
    std::array<double, 3> centre_mm;
    double diameter_mm;
    int hu;
};

// The ten spheres tabled above (the +2000 row first, diameters increasing).
const std::array<DetailSphere, 10> &detail_spheres();

// The detail phantom on a dims grid of spacing_mm voxels whose voxel (0, 0, 0) is centred at
// origin_mm (use detail::centred_origin's formula, -(dims - 1) / 2 * spacing, for the centred
// volume; another origin samples a part of the same phantom, as tests do at a finer spacing).
// Returns an i16 volume. Throws std::invalid_argument if a dimension is < 1, the voxel count
// exceeds 2^30, a spacing is not finite and > 0 or an origin coordinate is not finite.
ct::Volume make_detail_phantom(std::array<int, 3> dims, std::array<double, 3> spacing_mm,
                               std::array<double, 3> origin_mm);

}  // namespace drr::phantom
