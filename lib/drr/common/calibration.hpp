// SPDX-License-Identifier: Apache-2.0
#pragma once
// A clinic's HU-to-attenuation curve (drr_volume.calibration): checked, evaluated, and turned into
// the table of mu for every int16 HU that the ray casters read in place of the linear formula.
#include <cstddef>

#include "drr/common/status.hpp"
#include "drr/common/types.hpp"

namespace drr {

// One float per int16 value: table[hu + calibration_table_offset] is the curve's mu at hu.
inline constexpr std::size_t calibration_table_entries = 65536;
inline constexpr int calibration_table_offset = 32768;

// Status::ok for 2..max_calibration_points points with finite, strictly increasing HU and
// finite, non-decreasing mu in 0..max_mu_per_mm; else not_finite, argument or range (drr.h,
// drr_volume).
Status check_calibration(const CalibrationPoint *points, int count);

// The curve at `hu`: linear between neighbouring points, constant beyond the first and last.
double calibrated_mu(const CalibrationPoint *points, int count, double hu);

// Fills calibration_table_entries floats: the curve at every int16 value, rounded once.
void fill_calibration_table(const CalibrationPoint *points, int count, float *table);

}  // namespace drr
