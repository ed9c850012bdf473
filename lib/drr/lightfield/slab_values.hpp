// SPDX-License-Identifier: Apache-2.0
#pragma once
// How a slab stores its line integrals: float32, float16 (IEEE binary16), or uint16 times a scale
// fixed for the whole slab. Line integrals are finite and non-negative.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "drr/common/status.hpp"

namespace drr {

enum class SlabValueType : std::int32_t { f32 = 1, f16 = 2, u16 = 3 };

inline std::size_t slab_value_bytes(SlabValueType type) { return type == SlabValueType::f32 ? 4 : 2; }

// binary16 to float, exact for every half (subnormals, infinities and NaN included).
inline float half_to_float(std::uint16_t h) {
    const std::uint32_t sign = std::uint32_t(h & 0x8000u) << 16;
    const std::uint32_t exponent = (h >> 10) & 0x1fu;
    const std::uint32_t mantissa = h & 0x3ffu;
    std::uint32_t bits;
    if (exponent == 0x1fu) {
        bits = sign | 0x7f800000u | (mantissa << 13);
    } else if (exponent != 0) {
        bits = sign | ((exponent + 112u) << 23) | (mantissa << 13);
    } else {
        // Zero or subnormal: mantissa x 2^-24, exact in float.
        float magnitude = float(mantissa) * (1.0f / 16777216.0f);
        std::uint32_t m;
        std::memcpy(&m, &magnitude, sizeof m);
        bits = sign | m;
    }
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
}

// float to binary16, rounding to nearest, ties to even; beyond the half range: infinity.
inline std::uint16_t float_to_half(float f) {
    std::uint32_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    const std::uint16_t sign = std::uint16_t((bits >> 16) & 0x8000u);
    const std::uint32_t magnitude = bits & 0x7fffffffu;
    if (magnitude >= 0x7f800000u)  // infinity or NaN (kept quiet)
        return std::uint16_t(sign | 0x7c00u | (magnitude > 0x7f800000u ? 0x200u : 0u));
    if (magnitude >= 0x477ff000u) return std::uint16_t(sign | 0x7c00u);  // rounds beyond 65504
    if (magnitude < 0x38800000u) {
        // Below the smallest normal half: a multiple of 2^-24, rounded to nearest even.
        float a;
        std::memcpy(&a, &magnitude, sizeof a);
        const float scaled = a * 16777216.0f;  // exact: a power of two
        std::uint32_t q = std::uint32_t(scaled);
        const float rest = scaled - float(q);
        if (rest > 0.5f || (rest == 0.5f && (q & 1u))) ++q;
        return std::uint16_t(sign | q);
    }
    // Normal: drop 13 mantissa bits with round to nearest even (a carry may bump the exponent).
    const std::uint32_t rebased = magnitude - (112u << 23);
    const std::uint32_t rounded = rebased + 0xfffu + ((rebased >> 13) & 1u);
    return std::uint16_t(sign | (rounded >> 13));
}

// Whether `count` samples of `type` at `bytes` (little-endian) are all finite, >= 0 and at most
// max_line_integral (a u16 unit always is: the header's scale is bounded). One pass.
bool slab_values_valid(SlabValueType type, const unsigned char *bytes, std::size_t count);

// Encodes line integrals as samples of `type` (little-endian bytes at `out`); see drr.h,
// drr_slab_encode_values(). Checks every value before it writes a byte.
Status encode_slab_values(const float *values, std::size_t count, SlabValueType type, double scale, unsigned char *out);

}  // namespace drr
