// SPDX-License-Identifier: Apache-2.0
// The CT's fingerprint, which tells a slab made for this CT from others: light field only, so a
// build without light fields (DRR_WITH_LIGHTFIELD=OFF) leaves this file and the checksum out.
#include "drr/lightfield/ct_fingerprint.hpp"

#include <cstdint>

#include "drr/lightfield/checksum.hpp"

namespace drr {

// The voxels are hashed as they lie in memory: little-endian on every target this library
// builds for, so a slab built on the host checks against the controller's copy of the CT.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "fingerprints assume little-endian voxels");

std::uint64_t ct_fingerprint(const VoxelGrid &grid, double mu_water_per_mm, double air_threshold_hu,
                             const CalibrationPoint *calibration, int calibration_points) {
    Checksum64 sum(0x4354u);  // "CT"
    const auto add_double = [&sum](double x) { sum.add(&x, sizeof x); };
    for (int a = 0; a < 3; ++a) {
        const std::int32_t n = grid.dims[a];
        sum.add(&n, sizeof n);
    }
    for (int a = 0; a < 3; ++a) add_double(grid.spacing_mm[a]);
    for (int a = 0; a < 3; ++a) add_double(grid.origin_mm[a]);
    if (!grid.axis_aligned)
        for (double d : grid.direction) add_double(d);
    const std::int32_t type = static_cast<std::int32_t>(grid.voxel_type);
    sum.add(&type, sizeof type);
    add_double(mu_water_per_mm);
    add_double(air_threshold_hu);
    for (int p = 0; p < calibration_points; ++p) {
        add_double(calibration[p].hu);
        add_double(calibration[p].mu_per_mm);
    }
    const std::size_t voxel_bytes = grid.voxel_type == VoxelType::i16_hu ? 2 : 4;
    sum.add(grid.voxels,
            std::size_t(grid.dims[0]) * std::size_t(grid.dims[1]) * std::size_t(grid.dims[2]) * voxel_bytes);
    return sum.value();
}

}  // namespace drr
