// SPDX-License-Identifier: Apache-2.0
#include "common/slab_fit.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

namespace drr::tools {
namespace {

// Least-squares coefficients of `m` hats at fine positions r * (k + 1) (hat half-width r) fitting
// the fine samples y[j * stride] from the first sample to the last, j = r .. m * r, where the
// light field interpolates: normal equations (tridiagonal Gram matrix of the discrete hats),
// solved by the Thomas algorithm. The hats' outer halves beyond the end samples are left out:
// there the model falls to 0 and the line integrals do not, which biased the end samples (a
// constant slice came back 17-24% high at the ends, a review found).
template <typename Value>
void fit_axis(int m, int r, const Value *y, std::size_t stride, double *out, std::vector<double> &scratch) {
    scratch.assign(std::size_t(4 * m), 0.0);
    double *diag = scratch.data(), *off = diag + m, *rhs = off + m, *c = rhs + m;
    for (int k = 0; k < m; ++k) {
        const int centre = r * (k + 1);
        for (int j = std::max(centre - r + 1, r); j < std::min(centre + r, m * r + 1); ++j) {
            const double w = 1.0 - double(std::abs(j - centre)) / double(r);
            diag[k] += w * w;
            rhs[k] += w * double(y[std::size_t(j) * stride]);
            if (k + 1 < m && j > centre) off[k] += w * (1.0 - double(centre + r - j) / double(r));
        }
    }
    for (int k = 0; k < m; ++k) {
        const double lower = k > 0 ? off[k - 1] : 0.0;
        const double denom = diag[k] - (k > 0 ? lower * c[k - 1] : 0.0);
        c[k] = off[k] / denom;
        out[k] = (rhs[k] - (k > 0 ? lower * out[k - 1] : 0.0)) / denom;
    }
    for (int k = m - 2; k >= 0; --k) out[k] -= c[k] * out[k + 1];
}

}  // namespace

drr_slab_info fine_slice_info(const drr_slab_info &info, int r) {
    drr_slab_info fine = info;
    for (drr_slab_axis *a : {&fine.s, &fine.t}) {
        a->step_mm /= double(r);
        a->first_mm -= double(r) * a->step_mm;
        a->count = (a->count + 1) * r + 1;
    }
    fine.value_type = DRR_SLAB_F32;
    fine.scale = 1.0;
    fine.payload_bytes = std::uint64_t(fine.u.count) * std::uint64_t(fine.v.count) * std::uint64_t(fine.s.count) *
                         std::uint64_t(fine.t.count) * 4u;
    return fine;
}

void fit_slice(const drr_slab_info &info, int r, const float *fine, float *out) {
    const int ms = info.s.count, mt = info.t.count;
    const int fs = (ms + 1) * r + 1, ft = (mt + 1) * r + 1;
    // Along s on every fine row, then along t on every fitted column (kept in double between).
    std::vector<double> along_s(std::size_t(ft) * std::size_t(ms));
    std::vector<double> coefficients(std::size_t(std::max(ms, mt))), scratch;
    for (int j = 0; j < ft; ++j) {
        fit_axis(ms, r, fine + std::size_t(j) * std::size_t(fs), 1, coefficients.data(), scratch);
        for (int k = 0; k < ms; ++k) along_s[std::size_t(j) * std::size_t(ms) + std::size_t(k)] = coefficients[std::size_t(k)];
    }
    for (int k = 0; k < ms; ++k) {
        fit_axis(mt, r, along_s.data() + k, std::size_t(ms), coefficients.data(), scratch);
        for (int j = 0; j < mt; ++j)
            out[std::size_t(j) * std::size_t(ms) + std::size_t(k)] = float(std::max(0.0, coefficients[std::size_t(j)]));
    }
}

}  // namespace drr::tools
