// SPDX-License-Identifier: Apache-2.0
// The light-field row kernel for 8 pixels at a time with AVX2 gathers, for x86-64 builds whose
// baseline lacks AVX2; chosen at run time when the CPU has AVX2 and F16C. It performs the
// scalar kernel's operations in the same order on the same types (doubles for the ray's grid
// coordinates, floats for the blends, no FMA), so every pixel has the scalar kernel's bits.
// Elsewhere this file defines the stubs that say it is absent.
#include "drr/lightfield/lightfield.hpp"

#if defined(__x86_64__) && !defined(__AVX2__) && !defined(DRR_PORTABLE_VECTORS) && \
    (defined(__GNUC__) || defined(__clang__))

#include <cpuid.h>
#include <cstdint>
#include <immintrin.h>

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2,f16c"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2,f16c")
#endif

namespace drr::lightfield_detail {
namespace {

struct Cells {
    __m256i index;  // sample index along the axis, 8 pixels
    __m256 weight;  // weight of the upper sample
};

// cell_of() of lightfield.cpp for 4 coordinates: clamp (NaN to 0), truncate, weight with the
// same snapping.
inline void cell_of4(__m256d g, double top, __m128i *cell, __m128 *weight) {
    const __m256d zero = _mm256_setzero_pd();
    const __m256d at_least_zero = _mm256_cmp_pd(g, zero, _CMP_GE_OQ);  // false for NaN
    const __m256d clamped = _mm256_blendv_pd(zero, _mm256_min_pd(g, _mm256_set1_pd(top)), at_least_zero);
    const __m128i truncated = _mm256_cvttpd_epi32(clamped);
    __m256d w = _mm256_sub_pd(g, _mm256_cvtepi32_pd(truncated));
    w = _mm256_blendv_pd(w, zero, _mm256_cmp_pd(w, _mm256_set1_pd(0x1p-24), _CMP_LT_OQ));
    w = _mm256_blendv_pd(w, _mm256_set1_pd(1.0), _mm256_cmp_pd(w, _mm256_set1_pd(1.0), _CMP_GT_OQ));
    *cell = truncated;
    *weight = _mm256_cvtpd_ps(w);
}

inline Cells cells_of(__m256d low4, __m256d high4, int count) {
    __m128i cell_low, cell_high;
    __m128 weight_low, weight_high;
    cell_of4(low4, double(count - 2), &cell_low, &weight_low);
    cell_of4(high4, double(count - 2), &cell_high, &weight_high);
    return Cells{_mm256_set_m128i(cell_high, cell_low), _mm256_set_m128(weight_high, weight_low)};
}

// (1 - w) a + w b, as blend() of lightfield.cpp.
inline __m256 blend8(__m256 a, __m256 b, __m256 w) {
    return _mm256_add_ps(_mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(1.0f), w), a), _mm256_mul_ps(w, b));
}

// Reads 8 samples by index. The 16-bit reads take the 32-bit word that ends at the sample (its
// upper half, little-endian): the slab header lies before the payload, so the word never leaves
// the blob, whereas the word starting at the last sample would.
struct ReadF32 {
    const float *p;
    __m256 operator()(__m256i i) const { return _mm256_i32gather_ps(p, i, 4); }
};

inline __m256i words16(const std::uint16_t *p, __m256i i) {
    const __m256i word = _mm256_i32gather_epi32(reinterpret_cast<const int *>(p - 1), i, 2);
    return _mm256_srli_epi32(word, 16);
}

struct ReadU16 {
    const std::uint16_t *p;
    __m256 operator()(__m256i i) const { return _mm256_cvtepi32_ps(words16(p, i)); }
};

struct ReadF16 {
    const std::uint16_t *p;
    __m256 operator()(__m256i i) const {
        const __m256i v = words16(p, i);
        const __m128i halves = _mm_packus_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
        return _mm256_cvtph_ps(halves);
    }
};

// Affine2::at() for pixels a .. a + 3 of row b, evaluated as (at0 + a * per_a) + b * per_b.
inline __m256d at4(const Affine2 &f, __m256d a, double b) {
    return _mm256_add_pd(_mm256_add_pd(_mm256_set1_pd(f.at0), _mm256_mul_pd(a, _mm256_set1_pd(f.per_a))),
                         _mm256_set1_pd(b * f.per_b));
}

// u0 + u_per_x * x and the like.
inline __m256d grid4(double origin, double per, __m256d x) {
    return _mm256_add_pd(_mm256_set1_pd(origin), _mm256_mul_pd(_mm256_set1_pd(per), x));
}

template <typename Read>
int rows8(const SlabGeometry &g, const LightfieldImage &im, int b, int a0, int a1, float unit, Read read, float *row) {
    const int nu = g.u.count, nv = g.v.count, ns = g.s.count, nt = g.t.count;
    const __m256i step_s = _mm256_set1_epi32(1), step_t = _mm256_set1_epi32(ns);
    const __m256i step_v = _mm256_set1_epi32(ns * nt), step_u = _mm256_set1_epi32(ns * nt * nv);
    const double bd = double(b);
    int a = a0;
    for (; a + 8 <= a1; a += 8) {
        Cells u, v, s, t;
        {
            __m256d xs[2], ys[2];
            for (int h = 0; h < 2; ++h) {
                const __m256d pixel = _mm256_setr_pd(double(a + 4 * h), double(a + 4 * h + 1), double(a + 4 * h + 2),
                                                     double(a + 4 * h + 3));
                const __m256d per_depth = _mm256_div_pd(_mm256_set1_pd(1.0), at4(im.depth, pixel, bd));
                xs[h] = _mm256_mul_pd(at4(im.along_u, pixel, bd), per_depth);
                ys[h] = _mm256_mul_pd(at4(im.along_v, pixel, bd), per_depth);
            }
            u = cells_of(grid4(im.u0, im.u_per_x, xs[0]), grid4(im.u0, im.u_per_x, xs[1]), nu);
            v = cells_of(grid4(im.v0, im.v_per_y, ys[0]), grid4(im.v0, im.v_per_y, ys[1]), nv);
            s = cells_of(grid4(im.s0, im.s_per_x, xs[0]), grid4(im.s0, im.s_per_x, xs[1]), ns);
            t = cells_of(grid4(im.t0, im.t_per_y, ys[0]), grid4(im.t0, im.t_per_y, ys[1]), nt);
        }
        // slab_sample_index(): ((iu * nv + iv) * nt + it) * ns + is.
        const __m256i base = _mm256_add_epi32(
            _mm256_mullo_epi32(
                _mm256_add_epi32(_mm256_mullo_epi32(_mm256_add_epi32(_mm256_mullo_epi32(u.index, _mm256_set1_epi32(nv)),
                                                                     v.index),
                                                    _mm256_set1_epi32(nt)),
                                 t.index),
                _mm256_set1_epi32(ns)),
            s.index);
        __m256 corner[4];
        for (int c = 0; c < 4; ++c) {
            __m256i at = base;
            if (c & 2) at = _mm256_add_epi32(at, step_u);
            if (c & 1) at = _mm256_add_epi32(at, step_v);
            const __m256i up_t = _mm256_add_epi32(at, step_t);
            const __m256 low = blend8(read(at), read(_mm256_add_epi32(at, step_s)), s.weight);
            const __m256 high = blend8(read(up_t), read(_mm256_add_epi32(up_t, step_s)), s.weight);
            corner[c] = blend8(low, high, t.weight);
        }
        const __m256 value = blend8(blend8(corner[0], corner[1], v.weight), blend8(corner[2], corner[3], v.weight),
                                    u.weight);
        _mm256_storeu_ps(row + a, _mm256_mul_ps(value, _mm256_set1_ps(unit)));
    }
    return a;
}

}  // namespace

int row_avx2(const Slab &slab, const LightfieldImage &image, int b, int a0, int a1, float *row) {
    const SlabGeometry &g = slab.geometry;
    switch (slab.type) {
    case SlabValueType::f32:
        return rows8(g, image, b, a0, a1, 1.0f, ReadF32{static_cast<const float *>(slab.samples)}, row);
    case SlabValueType::f16:
        return rows8(g, image, b, a0, a1, 1.0f, ReadF16{static_cast<const std::uint16_t *>(slab.samples)}, row);
    case SlabValueType::u16:
        return rows8(g, image, b, a0, a1, float(slab.scale), ReadU16{static_cast<const std::uint16_t *>(slab.samples)},
                     row);
    }
    return a0;
}

}  // namespace drr::lightfield_detail

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

// Outside the AVX2 region: this runs on every CPU, also those without AVX2.
namespace drr::lightfield_detail {
namespace {

// F16C from CPUID leaf 1 (ECX bit 29): clang 14's __builtin_cpu_supports does not know it; AVX2
// from the builtin, which also checks that the OS saves the AVX registers. Asked once, at load
// time: CPUID is a VM exit under a hypervisor, too slow for every image.
bool cpu_has_avx2_f16c() {
    unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
    const bool f16c = __get_cpuid(1, &eax, &ebx, &ecx, &edx) && (ecx & (1u << 29)) != 0;
    __builtin_cpu_init();
    return f16c && __builtin_cpu_supports("avx2");
}
const bool avx2_f16c = cpu_has_avx2_f16c();

}  // namespace

bool avx2_kernel_available() { return avx2_f16c; }

}  // namespace drr::lightfield_detail

#else

namespace drr::lightfield_detail {

bool avx2_kernel_available() { return false; }

int row_avx2(const Slab &, const LightfieldImage &, int, int a0, int, float *) { return a0; }

}  // namespace drr::lightfield_detail

#endif
