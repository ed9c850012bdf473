// SPDX-License-Identifier: Apache-2.0
#include "drr/lightfield/checksum.hpp"

#include <cstring>

namespace drr {
namespace {

// Odd constants with well-mixed bits (from the golden ratio and its kin).
constexpr std::uint64_t prime1 = 0x9E3779B185EBCA87ull;
constexpr std::uint64_t prime2 = 0xC2B2AE3D27D4EB4Full;
constexpr std::uint64_t prime3 = 0x165667B19E3779F9ull;

inline std::uint64_t rotate_left(std::uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }

// Words are read little-endian on every target, so that a slab checks the same on any machine.
inline std::uint64_t load_le64(const unsigned char *p) {
    std::uint64_t x;
    std::memcpy(&x, p, sizeof x);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    x = __builtin_bswap64(x);
#endif
    return x;
}

inline std::uint64_t mix_word(std::uint64_t lane, std::uint64_t word) {
    return rotate_left(lane + word * prime2, 31) * prime1;
}

inline void mix_stripe(std::uint64_t lane[4], const unsigned char *stripe) {
    for (int k = 0; k < 4; ++k) lane[k] = mix_word(lane[k], load_le64(stripe + 8 * k));
}

}  // namespace

Checksum64::Checksum64(std::uint64_t seed)
    : lane_{seed + prime1 + prime2, seed + prime2, seed, seed - prime1}, pending_{} {}

void Checksum64::add(const void *data, std::size_t bytes) {
    if (bytes == 0) return;  // data may be null then
    const auto *p = static_cast<const unsigned char *>(data);
    total_ += bytes;
    if (pending_bytes_ > 0) {
        const std::size_t take = bytes < 32 - pending_bytes_ ? bytes : 32 - pending_bytes_;
        std::memcpy(pending_ + pending_bytes_, p, take);
        pending_bytes_ += take;
        p += take;
        bytes -= take;
        if (pending_bytes_ < 32) return;
        mix_stripe(lane_, pending_);
        pending_bytes_ = 0;
    }
    for (; bytes >= 32; bytes -= 32, p += 32) mix_stripe(lane_, p);
    std::memcpy(pending_, p, bytes);
    pending_bytes_ = bytes;
}

std::uint64_t Checksum64::value() const {
    std::uint64_t h =
        rotate_left(lane_[0], 1) + rotate_left(lane_[1], 7) + rotate_left(lane_[2], 12) + rotate_left(lane_[3], 18);
    for (int k = 0; k < 4; ++k) h = (h ^ mix_word(0, lane_[k])) * prime1 + prime3;
    h += total_;
    // The bytes of the last, partial stripe, one at a time.
    for (std::size_t i = 0; i < pending_bytes_; ++i) h = rotate_left(h ^ (pending_[i] * prime3), 11) * prime1;
    // Final avalanche: every input bit reaches every output bit.
    h ^= h >> 33;
    h *= prime2;
    h ^= h >> 29;
    h *= prime3;
    h ^= h >> 32;
    return h;
}

std::uint64_t checksum64(const void *data, std::size_t bytes, std::uint64_t seed) {
    Checksum64 sum(seed);
    sum.add(data, bytes);
    return sum.value();
}

}  // namespace drr
