// SPDX-License-Identifier: Apache-2.0
#pragma once
// The accuracy record of a slab header: what the slab builder measured of the slab it built (the
// light field against the exact walk at poses of the search space), so that a controller's
// commissioning record can show the accuracy of the slab it was given. It sits in bytes the
// header's fields leave free (slab_accuracy_offset on), tagged and versioned on its own: a header
// without it reads as "not measured", and a reader that knows no record ignores it, so the slab
// format version stays 1. The header checksum covers it.
#include <cstddef>
#include <cstdint>

#include "drr/common/status.hpp"

namespace drr {

inline constexpr std::uint32_t slab_accuracy_version = 1;
inline constexpr std::size_t slab_accuracy_offset = 640;  // the header's fields end at byte 516
inline constexpr int max_accuracy_poses = 1 << 20;
inline constexpr int max_fit_supersample = 16;

// See drr.h, drr_slab_accuracy, for what each field means.
struct SlabAccuracy {
    int poses = 0;  // 0: not measured, and every other field 0
    std::uint32_t seed = 0;
    int reference_method = 0;
    int fit_supersample = 0;  // how the samples were made: 0 point samples, 2..max fitted
    double psnr_median_db = 0.0, psnr_worst_db = 0.0;
    double rmse_median = 0.0, rmse_worst = 0.0;
    double max_abs_error = 0.0;
    double edge_threshold = 0.0;
    double top_bone_edge = 0.0, top_skin_edge = 0.0, top_elsewhere = 0.0;
    double area_bone_edge = 0.0, area_skin_edge = 0.0, area_elsewhere = 0.0;
    double target_psnr_db = 0.0, target_worst_psnr_db = 0.0, target_max_error = 0.0;
};

// Status::ok when the record is consistent (drr.h states the rules); Status::format otherwise.
Status check_slab_accuracy(const SlabAccuracy &a);

// The record of `header` (slab_header_bytes, already checked by read_slab_header()): none (all
// zero) when the header holds none; Status::version for a record of another version,
// Status::format for an inconsistent one.
Status read_slab_accuracy(const unsigned char *header, SlabAccuracy *out);

// Writes the record into `header` (slab_header_bytes of a valid header) and its checksum anew;
// a record with poses 0 clears it. Status::format for an inconsistent record (header untouched).
Status write_slab_accuracy(const SlabAccuracy &a, unsigned char *header);

}  // namespace drr
