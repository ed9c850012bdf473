// SPDX-License-Identifier: Apache-2.0
#pragma once
// The embedded default CT: a synthetic adult chest, supine, in int16 Hounsfield units.
//
// CT frame (mm), volume centred on (0, 0, 0):
//   x lateral, + = patient left; y longitudinal, + = superior (head); z AP, + = anterior.
// Anatomy, defined analytically in mm, so it looks the same at any dims and spacing:
//   outside air                                          -1000
//   body: elliptic cylinder 300 mm wide, 210 mm deep, y in [-200, 200]
//     skin (2 mm)                                          +30
//     subcutaneous fat (12 mm)                            -100
//     muscle, mediastinum, heart, aorta, SVC, diaphragm    +40
//   lungs (tapered to apices at y = 175, on the domes)    -850, +-45 smooth texture, denser at the back
//   pulmonary vessels (tapered trees from each hilum)      +40
//   trachea, bronchi, gastric gas bubble                 -1000
//   vertebral body shell / interior                   +800 / +250  (one vertebra every 26 mm)
//   intervertebral discs                                   +80
//   neural arch, transverse and spinous processes         +700
//   12 pairs of ribs, cortex / interior               +700 / +250  (26 mm apart, sloping)
//   costal cartilage                                      +120
//   sternum                                               +400
//   clavicles, cortex / interior                      +700 / +250
//   liver (right, under the higher right dome)             +60
//   spleen                                                 +50
// Voxels whose 6-neighbourhood crosses a tissue boundary are the mean of 2x2x2 sub-samples
// (partial volume), so values in between occur at boundaries.
#include <array>

#include "phantom/ct_volume.hpp"

namespace drr::phantom {

// The chest sampled on a dims[0] x dims[1] x dims[2] grid of spacing_mm voxels (i along x, j
// along y, k along z), origin = -(dims - 1) / 2 * spacing so the volume is centred on (0, 0, 0).
// Anatomy outside the volume box is cut off. Returns an i16 volume. The result is bitwise the
// same for any OpenMP thread count. Throws std::invalid_argument if a dimension is < 1, the voxel
// count exceeds 2^30, or a spacing is not finite and > 0.
// The reference study: make_torso({256, 256, 256}, {2.0, 2.0, 2.0}).
ct::Volume make_torso(std::array<int, 3> dims, std::array<double, 3> spacing_mm);

}  // namespace drr::phantom
