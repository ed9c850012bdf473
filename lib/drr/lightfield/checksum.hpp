// SPDX-License-Identifier: Apache-2.0
#pragma once
// A 64-bit checksum for slab payloads, slab headers and CT fingerprints. Not cryptographic: it
// tells a corrupt, truncated or different byte string from the one a tool wrote, fast enough to
// check a slab of hundreds of MB when it is attached (one pass, four independent lanes).
#include <cstddef>
#include <cstdint>

namespace drr {

// Incremental form: feed bytes in any pieces; the value depends on the bytes alone.
class Checksum64 {
public:
    explicit Checksum64(std::uint64_t seed = 0);
    void add(const void *data, std::size_t bytes);
    std::uint64_t value() const;

private:
    std::uint64_t lane_[4];
    std::uint64_t total_ = 0;    // bytes fed
    unsigned char pending_[32];  // a stripe not yet full
    std::size_t pending_bytes_ = 0;
};

std::uint64_t checksum64(const void *data, std::size_t bytes, std::uint64_t seed = 0);

}  // namespace drr
