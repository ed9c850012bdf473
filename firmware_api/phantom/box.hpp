// SPDX-License-Identifier: Apache-2.0
#pragma once
// Analytic test phantoms: a voxel-aligned box, and a smooth blob for comparing trilinear
// sampling against exact ray casting.
#include <array>

#include "phantom/ct_volume.hpp"

namespace drr::phantom {

// A dims volume with the given spacing and origin (CT-frame centre of voxel (0, 0, 0)), whose
// voxels with index in [box_lo, box_hi] (inclusive, on every axis) hold `value` and all others
// `background`: HU for VoxelKind::i16, attenuation per mm for VoxelKind::f32. The box's CT-frame
// extent is exactly box_extent_mm(spacing_mm, origin_mm, box_lo, box_hi).
// Throws std::invalid_argument if a dimension is < 1 or the voxel count exceeds 2^30, a spacing
// is not finite and > 0, an origin coordinate is not finite, box_lo > box_hi or either lies
// outside [0, dims - 1], or value/background is not finite (for i16: not an integer in
// [-32768, 32767]).
ct::Volume make_box_phantom(std::array<int, 3> dims, std::array<double, 3> spacing_mm, std::array<double, 3> origin_mm,
                            std::array<int, 3> box_lo, std::array<int, 3> box_hi, double value, ct::VoxelKind kind,
                            double background);

// The CT-frame extent (mm) of the voxels with index in [box_lo, box_hi]:
// {x_lo, y_lo, z_lo, x_hi, y_hi, z_hi} with lo = origin + (box_lo - 1/2) * spacing and
// hi = origin + (box_hi + 1/2) * spacing. No checks (any integers give the formula's value).
std::array<double, 6> box_extent_mm(std::array<double, 3> spacing_mm, std::array<double, 3> origin_mm,
                                    std::array<int, 3> box_lo, std::array<int, 3> box_hi);

// A smooth f32 phantom in attenuation per mm, centred on (0, 0, 0) (origin = -(dims - 1) / 2 *
// spacing): the sum of four compactly supported bumps (1 - r^2)^3, C2-smooth, maximum about
// 0.02 /mm near the centre, and exactly 0 within 7.5% of the box size from every face. Each voxel
// holds smooth_phantom_mu at its centre. Throws std::invalid_argument like make_box_phantom.
ct::Volume make_smooth_phantom(std::array<int, 3> dims, std::array<double, 3> spacing_mm);

// The smooth phantom's attenuation per mm at CT point p_mm, for a volume of the given dims and
// spacing (the bumps scale with the volume box). No checks.
double smooth_phantom_mu(std::array<int, 3> dims, std::array<double, 3> spacing_mm, std::array<double, 3> p_mm);

}  // namespace drr::phantom
