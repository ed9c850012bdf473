// SPDX-License-Identifier: Apache-2.0
#pragma once
// The blocks phantom: large uniform regions bounded by flat, axis-aligned faces, in int16 HU. A
// CT unlike the chest (no smooth anatomy, no partial volume): the DRR's edges are straight and
// its plateaus flat, so light-field interpolation error shows where rays graze a face.
//
// CT frame (mm), volume centred on (0, 0, 0), axes as the torso's (x lateral, + = patient left;
// y longitudinal, + = head; z AP, + = anterior). Later regions overwrite earlier ones:
//   outside air                                                 -1000
//   body  x [-152, 152)  y [-200, 200)  z [-104, 104)   water      0   (304 x 208 mm, long in y)
//   bone  x [  24,  80)  y [-120,  88)  z [ -64, -16)   dense  +1200   (posterior, patient left)
//   lung  x [-112, -32)  y [ -40, 160)  z [ -40,  72)   lung    -700   (patient right)
// Every face lies on a multiple of 8 mm: on a voxel boundary for even dims at 1, 2, 4 or 8 mm
// spacing (the default 256^3 at 2 mm included). A voxel belongs to a region iff its centre lies in
// it, so on other grids each face moves to the nearest voxel boundary. All faces are parallel to
// the central ray of an AP view (beam along z) and of a lateral view (beam along x) at the
// identity pose. AP rays cross bone or lung, never both (their x ranges are apart); lateral rays
// at y in [-40, 88) and z in [-40, -16) cross both.
#include <array>

#include "phantom/ct_volume.hpp"

namespace drr::phantom {

struct BlockRegion {
    const char *name;
    std::array<double, 3> lo_mm, hi_mm;  // [lo, hi) in the CT frame
    int hu;
};

// The regions in the order they are filled (body, bone, lung), as tabled above.
const std::array<BlockRegion, 3> &block_regions();

// The blocks sampled on a dims grid of spacing_mm voxels, centred on (0, 0, 0) (origin = -(dims -
// 1) / 2 * spacing), cut off at the volume box. Returns an i16 volume. Throws
// std::invalid_argument if a dimension is < 1, the voxel count exceeds 2^30, or a spacing is not
// finite and > 0.
ct::Volume make_blocks_phantom(std::array<int, 3> dims, std::array<double, 3> spacing_mm);

}  // namespace drr::phantom
