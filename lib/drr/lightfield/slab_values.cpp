// SPDX-License-Identifier: Apache-2.0
#include "drr/lightfield/slab_values.hpp"

#include <cmath>
#include <cstring>

#include "drr/common/types.hpp"

namespace drr {
namespace {

void store_le16(std::uint16_t x, unsigned char *out) {
    out[0] = static_cast<unsigned char>(x);
    out[1] = static_cast<unsigned char>(x >> 8);
}

}  // namespace

bool slab_values_valid(SlabValueType type, const unsigned char *bytes, std::size_t count) {
    switch (type) {
    case SlabValueType::f32:
        for (std::size_t i = 0; i < count; ++i) {
            const std::uint32_t bits = std::uint32_t(bytes[4 * i]) | std::uint32_t(bytes[4 * i + 1]) << 8 |
                                       std::uint32_t(bytes[4 * i + 2]) << 16 | std::uint32_t(bytes[4 * i + 3]) << 24;
            // Not an infinity or NaN, not below zero (sign set on a non-zero), not above the largest
            // line integral (positive floats order as their bits).
            if (bits > 0x80000000u) return false;
            float value;
            std::memcpy(&value, &bits, sizeof value);
            if (!(double(value) <= max_line_integral)) return false;
        }
        return true;
    case SlabValueType::f16:
        for (std::size_t i = 0; i < count; ++i) {
            const std::uint16_t bits = std::uint16_t(bytes[2 * i] | bytes[2 * i + 1] << 8);
            if ((bits & 0x7c00u) == 0x7c00u || bits > 0x8000u) return false;
        }
        return true;
    case SlabValueType::u16: return true;
    }
    return false;
}

Status encode_slab_values(const float *values, std::size_t count, SlabValueType type, double scale,
                          unsigned char *out) {
    if (type != SlabValueType::f32 && type != SlabValueType::f16 && type != SlabValueType::u16) return Status::argument;
    if (type == SlabValueType::u16 && !std::isfinite(scale)) return Status::not_finite;
    if (type == SlabValueType::u16 && !(scale > 0.0)) return Status::argument;
    for (std::size_t i = 0; i < count; ++i) {
        if (!std::isfinite(values[i])) return Status::not_finite;
        if (values[i] < 0.0f) return Status::argument;
        if (double(values[i]) > max_line_integral) return Status::range;
        if (type == SlabValueType::u16 && std::nearbyint(double(values[i]) / scale) > 65535.0) return Status::range;
        if (type == SlabValueType::f16 && (float_to_half(values[i]) & 0x7c00u) == 0x7c00u) return Status::range;
    }
    for (std::size_t i = 0; i < count; ++i) {
        switch (type) {
            case SlabValueType::f32: {
                std::uint32_t bits;
                std::memcpy(&bits, &values[i], sizeof bits);
                for (int b = 0; b < 4; ++b) out[4 * i + std::size_t(b)] = static_cast<unsigned char>(bits >> (8 * b));
                break;
            }
            case SlabValueType::f16: store_le16(float_to_half(values[i]), out + 2 * i); break;
            case SlabValueType::u16:
                store_le16(std::uint16_t(std::nearbyint(double(values[i]) / scale)), out + 2 * i);
                break;
        }
    }
    return Status::ok;
}

}  // namespace drr
