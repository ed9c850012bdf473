// SPDX-License-Identifier: Apache-2.0
#pragma once
// Seeded CT noise for the validation phantoms: what a real CT has and a synthetic one lacks, so
// that a light slab and a ray caster are compared on a CT whose every voxel differs from its
// neighbours.
#include <cstdint>

#include "phantom/ct_volume.hpp"

namespace drr::phantom {

// Adds zero-mean noise of standard deviation sigma_hu to every voxel of the i16 volume `vol`,
// then rounds and clamps to int16 (so air may read below -1000, as scanners write it, and
// clipped metal stays at +32767). The noise is the sum of 12 uniform deviates minus 6 (Irwin-Hall,
// variance exactly 1: Gaussian to within a tail cut at 6 sigma), each deviate 32 bits of a
// splitmix64 hash of (seed, voxel index, deviate): the same seed gives the same bits on every
// platform, standard library and OpenMP thread count (integer arithmetic, then one rounded
// multiply per voxel), and another seed other noise. sigma_hu == 0 leaves every voxel's bits.
// Throws std::invalid_argument if the volume is not i16 or sigma_hu is not finite and in
// [0, 1000].
void add_ct_noise(ct::Volume &vol, double sigma_hu, std::uint64_t seed);

}  // namespace drr::phantom
