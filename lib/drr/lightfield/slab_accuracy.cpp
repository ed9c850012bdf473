// SPDX-License-Identifier: Apache-2.0
#include "drr/lightfield/slab_accuracy.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <cstring>

#include "drr/common/types.hpp"
#include "drr/lightfield/le_bytes.hpp"
#include "drr/lightfield/slab_header.hpp"

namespace drr {
namespace {

constexpr unsigned char tag[8] = {'D', 'R', 'R', '-', 'A', 'C', 'C', 'U'};
constexpr std::size_t fields_offset = slab_accuracy_offset + 16;  // after tag, version, record size
constexpr std::size_t record_bytes = 16 + 16 + 15 * 8;
static_assert(slab_accuracy_offset + record_bytes <= slab_header_bytes - 8, "the record must fit before the checksum");

// The record's doubles, in file order.
template <typename Record>
auto doubles(Record &a) {
    return std::array<decltype(&a.psnr_median_db), 15>{
        &a.psnr_median_db, &a.psnr_worst_db,  &a.rmse_median,    &a.rmse_worst,           &a.max_abs_error,
        &a.edge_threshold, &a.top_bone_edge,  &a.top_skin_edge,  &a.top_elsewhere,        &a.area_bone_edge,
        &a.area_skin_edge, &a.area_elsewhere, &a.target_psnr_db, &a.target_worst_psnr_db, &a.target_max_error};
}

template <typename Io>
void fields(Io &io, SlabAccuracy &a) {
    io.i32(a.poses);
    io.word(a.seed);
    io.i32(a.reference_method);
    io.i32(a.fit_supersample);
    for (double *x : doubles(a)) io.f64(*x);
}

bool empty(const SlabAccuracy &a) {
    if (a.poses != 0 || a.seed != 0 || a.reference_method != 0 || a.fit_supersample != 0) return false;
    for (const double *x : doubles(a))
        if (*x != 0.0) return false;
    return true;
}

bool finite_non_negative(double x) { return std::isfinite(x) && x >= 0.0; }

bool share(double x) { return std::isfinite(x) && x >= 0.0 && x <= 1.0; }

// Shares of a partition: each in [0, 1], summing to 1 (to rounding), or all zero.
bool partition(double a, double b, double c, bool may_be_empty) {
    if (!share(a) || !share(b) || !share(c)) return false;
    const double sum = a + b + c;
    return std::abs(sum - 1.0) <= 1e-6 || (may_be_empty && sum == 0.0);
}

}  // namespace

Status check_slab_accuracy(const SlabAccuracy &a) {
    if (a.poses < 0 || a.poses > max_accuracy_poses) return Status::format;
    if (a.poses == 0) {
        return empty(a) ? Status::ok : Status::format;
    }
    if (a.reference_method != int(Method::siddon) && a.reference_method != int(Method::trilinear))
        return Status::format;
    if (a.fit_supersample < 0 || a.fit_supersample == 1 || a.fit_supersample > max_fit_supersample)
        return Status::format;
    if (std::isnan(a.psnr_median_db) || std::isnan(a.psnr_worst_db) || !(a.psnr_worst_db <= a.psnr_median_db))
        return Status::format;
    if (!finite_non_negative(a.rmse_median) || !finite_non_negative(a.rmse_worst) || !(a.rmse_median <= a.rmse_worst))
        return Status::format;
    // An image's largest error is at least its RMS error.
    if (!finite_non_negative(a.max_abs_error) || a.max_abs_error < a.rmse_worst * (1.0 - 1e-9)) return Status::format;
    // Every pose exact (RMSE 0) and a PSNR of +infinity at the worst pose say the same.
    const bool all_exact = a.rmse_worst == 0.0;
    if ((a.psnr_worst_db == std::numeric_limits<double>::infinity()) != all_exact) return Status::format;
    if (!finite_non_negative(a.edge_threshold)) return Status::format;
    if (!partition(a.top_bone_edge, a.top_skin_edge, a.top_elsewhere, a.max_abs_error == 0.0)) return Status::format;
    if (!partition(a.area_bone_edge, a.area_skin_edge, a.area_elsewhere, false)) return Status::format;
    if (!finite_non_negative(a.target_psnr_db) || !finite_non_negative(a.target_worst_psnr_db) ||
        !finite_non_negative(a.target_max_error))
        return Status::format;
    return Status::ok;
}

Status read_slab_accuracy(const unsigned char *header, SlabAccuracy *out) {
    const unsigned char *record = header + slab_accuracy_offset;
    SlabAccuracy a;
    if (std::memcmp(record, tag, sizeof tag) != 0) {
        // No record: the bytes must be as write_slab_header() left them.
        for (std::size_t i = 0; i < record_bytes; ++i)
            if (record[i] != 0) return Status::format;
        *out = a;
        return Status::ok;
    }
    if (le::get_u32(record + 8) != slab_accuracy_version) return Status::version;
    if (le::get_u32(record + 12) != record_bytes) return Status::format;
    le::Reader r(header, fields_offset);
    fields(r, a);
    const Status status = check_slab_accuracy(a);
    if (status != Status::ok) return status;
    *out = a;
    return Status::ok;
}

Status write_slab_accuracy(const SlabAccuracy &a, unsigned char *header) {
    if (check_slab_accuracy(a) != Status::ok) return Status::format;
    unsigned char *record = header + slab_accuracy_offset;
    std::memset(record, 0, record_bytes);
    if (a.poses > 0) {
        std::memcpy(record, tag, sizeof tag);
        le::put_u32(record + 8, slab_accuracy_version);
        le::put_u32(record + 12, std::uint32_t(record_bytes));
        SlabAccuracy copy = a;
        le::Writer w(header, fields_offset);
        fields(w, copy);
    }
    seal_slab_header(header);
    return Status::ok;
}

}  // namespace drr
