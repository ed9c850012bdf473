// SPDX-License-Identifier: Apache-2.0
#pragma once
// The slab file/blob header: what a slab was built for, its geometry and its payload, written
// little-endian into slab_header_bytes bytes whose last 8 are a checksum of the rest.
#include <cstddef>
#include <cstdint>

#include "drr/common/status.hpp"
#include "drr/common/types.hpp"
#include "drr/lightfield/slab_geometry.hpp"
#include "drr/lightfield/slab_values.hpp"

namespace drr {

inline constexpr std::uint32_t slab_format_version = 1;
inline constexpr std::size_t slab_header_bytes = 1024;
inline constexpr std::size_t slab_alignment = 64;
// Most samples of one (u, v) slice: a detector's worth (it is rendered as one image, and its
// size must fit a 32-bit size_t).
inline constexpr std::int64_t max_slab_slice_samples = std::int64_t(max_detector_pixels) * max_detector_pixels;
// Most shards a slab is split into (their slice ranges are computed in 64 bits).
inline constexpr int max_slab_shards = 65536;

struct SlabHeader {
    std::uint32_t version = slab_format_version;
    SlabValueType type = SlabValueType::f32;
    double scale = 1.0;
    SearchSpace search{};
    SlabSampling sampling{};
    ViewDesc view{};
    double isocenter_ct[3] = {0, 0, 0};
    std::uint64_t ct_fingerprint = 0;
    SlabGeometry geometry;
    std::uint64_t payload_bytes = 0;
    std::uint64_t payload_checksum = 0;
    int shard_index = 0;  // shard_count 1: the whole slab; else slices of it, as float32 (`type` is the whole slab's)
    int shard_count = 1;
};

// Slices (iu, iv), numbered iu * v.count + iv, of shard k of n: [first, end).
void slab_shard_slices(const SlabGeometry &g, int shard_index, int shard_count, std::uint64_t *first,
                       std::uint64_t *end);

// Payload bytes the header's geometry, value type and shard imply (0 when they overflow).
std::uint64_t slab_payload_bytes(const SlabHeader &h);

// Status::ok when every field is in range and consistent; Status::format otherwise.
Status check_slab_header(const SlabHeader &h);

// Writes the header (checked first: Status::format) to out[0 .. slab_header_bytes).
Status write_slab_header(const SlabHeader &h, unsigned char *out);

// Writes the checksum of header[0 .. slab_header_bytes - 8) into its last 8 bytes: after a
// change to the header's bytes (its accuracy record, slab_accuracy.hpp).
void seal_slab_header(unsigned char *header);

// Reads a header from `bytes` bytes: truncated, format (magic), version, checksum, format (fields).
Status read_slab_header(const unsigned char *in, std::size_t bytes, SlabHeader *out);

}  // namespace drr
