// SPDX-License-Identifier: Apache-2.0
// The trilinear packet kernel once more, compiled for AVX2 (8 lanes, no FMA: the same operations
// as the baseline kernel, so the same bits), for x86-64 builds whose baseline lacks AVX2; chosen
// at run time when the CPU has it. Elsewhere this file defines the stubs that say it is absent.
#include "drr/trilinear/trilinear_packet.hpp"

#if defined(__x86_64__) && !defined(__AVX2__) && !defined(DRR_PORTABLE_VECTORS) && \
    (defined(__GNUC__) || defined(__clang__))

#include <cmath>
#include <cstdint>
#include <cstring>
#include <immintrin.h>
#include <utility>

// Every header the kernel uses is read here, before the target region: only the kernel's own
// functions are compiled for AVX2.
#include "drr/common/calibration.hpp"
#include "drr/trilinear/trilinear.hpp"
#include "drr/trilinear/trilinear_ray.hpp"

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif

#define DRR_TRILINEAR_WIDE 1
#define DRR_TRILINEAR_KERNEL avx2
#include "drr/trilinear/trilinear_kernel.hpp"
#undef DRR_TRILINEAR_KERNEL
#undef DRR_TRILINEAR_WIDE

namespace drr::trilinear_detail {

void integrate_avx2(const TrilinearFan &fan, const double (*targets)[3], int count, double *integrals) {
    avx2::integrate(fan, targets, count, integrals);
}

}  // namespace drr::trilinear_detail

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

namespace drr::trilinear_detail {

bool avx2_kernel_available() { return __builtin_cpu_supports("avx2"); }

}  // namespace drr::trilinear_detail

#else

namespace drr::trilinear_detail {

bool avx2_kernel_available() { return false; }

void integrate_avx2(const TrilinearFan &, const double (*)[3], int, double *) {}

}  // namespace drr::trilinear_detail

#endif
