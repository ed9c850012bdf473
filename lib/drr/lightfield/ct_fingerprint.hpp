// SPDX-License-Identifier: Apache-2.0
#pragma once
// The CT's fingerprint, which tells a slab made for this CT from others (light field only).
#include <cstdint>

#include "drr/common/types.hpp"
#include "drr/common/volume.hpp"

namespace drr {

// Fingerprint of a CT as its line integrals see it: dimensions, spacing, origin, direction (when
// not the identity, so that an axis-aligned CT keeps the fingerprint it had before directions),
// voxel type, every voxel's bytes, mu of water, the air threshold and a calibration curve's points
// (when it has one). One pass over the voxels.
std::uint64_t ct_fingerprint(const VoxelGrid &grid, double mu_water_per_mm, double air_threshold_hu,
                             const CalibrationPoint *calibration, int calibration_points);

}  // namespace drr
