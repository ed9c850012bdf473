// SPDX-License-Identifier: Apache-2.0
#pragma once
// Building a scene's slabs through drr.h: plan each view's slab, compute its slices with the
// library's exact ray casting, encode them in the scene's value type.
#include <cstdint>
#include <string>
#include <vector>

#include "common/progress.hpp"
#include "common/scene.hpp"
#include "common/session.hpp"
#include "common/slab_file.hpp"

namespace drr::tools {

// A session set up to build the scene's slabs: Siddon + light field, the CT and every view.
struct SlabBuilder {
    Scene scene;
    CtInput ct;
    std::array<double, 3> isocenter{};
    Session session;

    SlabBuilder(const Scene &scene, int threads);
    // The plan of view `view`'s slab in the scene's value type (checksum 0, scale 1), at the
    // scene's spacings or at the ones given.
    drr_slab_info plan(int view) const;
    drr_slab_info plan(int view, double focal_mm, double image_mm) const;
};

// Slices [first, end) of the slab (numbered iu * v.count + iv), float32, slab order: point samples
// of the line integral, or with the scene's slab.fit_supersample r >= 2 each slice least-squares
// fitted to a slice rendered r times finer along s and t (common/slab_fit.hpp; r^2 times the rays).
std::vector<float> build_slices(SlabBuilder &builder, const drr_slab_info &info, std::uint64_t first, std::uint64_t end,
                                Progress *progress);

// The payload of a whole slab from its float32 samples, in info->value_type; sets the U16 scale
// (largest sample / 65535; 1 when every sample is 0) and payload_bytes.
std::vector<unsigned char> encode_payload(const std::vector<float> &samples, drr_slab_info *info);

// Every view's slab of the builder's scene, built in memory (progress on stderr): for the
// benchmarks that register with the light field without writing files.
std::vector<SlabBlob> build_scene_slabs(SlabBuilder &builder);

// "512MiB", "2G", "1000000": bytes (binary suffixes K, M, G, T with or without "iB").
std::uint64_t parse_bytes(const std::string &text);

}  // namespace drr::tools
