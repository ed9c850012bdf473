// SPDX-License-Identifier: Apache-2.0
#pragma once
// A volume's direction as files state it, made fit for the firmware.
#include "phantom/ct_volume.hpp"

namespace drr::io {

// True when the columns of `m` are unit and orthogonal within `tolerance`; then *out holds them
// made orthonormal to rounding (Gram-Schmidt in the order i, j, k; k keeps its side, so a
// mirrored matrix stays mirrored), cosines within 1e-6 of 0 or +-1 made exact first. Files print
// their cosines rounded; the firmware wants them orthonormal (DRR_DIRECTION_TOLERANCE) and an
// axis-aligned CT exactly so.
bool orthonormalise(const ct::Matrix3 &m, double tolerance, ct::Matrix3 *out);

}  // namespace drr::io
