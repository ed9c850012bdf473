// SPDX-License-Identifier: Apache-2.0
#include "drr/common/calibration.hpp"

#include <cmath>

namespace drr {

Status check_calibration(const CalibrationPoint *points, int count) {
    if (points == nullptr || count < 2 || count > max_calibration_points) return Status::argument;
    for (int p = 0; p < count; ++p)
        if (!std::isfinite(points[p].hu) || !std::isfinite(points[p].mu_per_mm)) return Status::not_finite;
    for (int p = 0; p < count; ++p) {
        if (points[p].mu_per_mm < 0.0) return Status::argument;
        if (p > 0 && !(points[p].hu > points[p - 1].hu)) return Status::argument;
        // Denser is never less attenuating: a dip would also make dense voxels air for clipping.
        if (p > 0 && points[p].mu_per_mm < points[p - 1].mu_per_mm) return Status::argument;
    }
    for (int p = 0; p < count; ++p)
        if (points[p].mu_per_mm > max_mu_per_mm) return Status::range;
    return Status::ok;
}

double calibrated_mu(const CalibrationPoint *points, int count, double hu) {
    if (hu <= points[0].hu) return points[0].mu_per_mm;
    for (int p = 1; p < count; ++p) {
        if (hu > points[p].hu) continue;
        const CalibrationPoint &a = points[p - 1], &b = points[p];
        const double t = (hu - a.hu) / (b.hu - a.hu);
        return a.mu_per_mm + t * (b.mu_per_mm - a.mu_per_mm);
    }
    return points[count - 1].mu_per_mm;
}

void fill_calibration_table(const CalibrationPoint *points, int count, float *table) {
    // calibrated_mu() itself, so that the table and the host's conversion of float HU agree to the
    // bit: at most 65536 x 64 steps, once per volume.
    for (std::size_t n = 0; n < calibration_table_entries; ++n)
        table[n] = float(calibrated_mu(points, count, double(int(n) - calibration_table_offset)));
}

}  // namespace drr
