// SPDX-License-Identifier: Apache-2.0
#include "phantom/ct_noise.hpp"

#include <cmath>
#include <cstddef>
#include <stdexcept>

#include "phantom/grid.hpp"

namespace drr::phantom {

namespace {

// splitmix64's output function (Steele, Lea and Flood 2014): a bijective mix of 64 bits.
std::uint64_t mix64(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

constexpr std::uint64_t golden = 0x9E3779B97F4A7C15ull;

// Standard deviate of voxel `index`: counter-based, so voxels need no order and no shared state.
double unit_deviate(std::uint64_t key, std::uint64_t index) {
    std::int64_t sum = 0;
    for (std::uint64_t m = 0; m < 6; ++m) {
        const std::uint64_t h = mix64(key + (index * 6 + m + 1) * golden);
        sum += std::int64_t(h & 0xFFFFFFFFull) + std::int64_t(h >> 32);
    }
    // Twelve (u + 1/2) / 2^32, u uniform in [0, 2^32), less 6: an exact integer over a power of
    // two, so the conversion to double is exact.
    constexpr std::int64_t two32 = std::int64_t(1) << 32;
    return double(sum + 6 - 6 * two32) / double(two32);
}

}  // namespace

void add_ct_noise(ct::Volume &vol, double sigma_hu, std::uint64_t seed) {
    if (vol.kind != ct::VoxelKind::i16) throw std::invalid_argument("add_ct_noise: needs an int16 HU volume");
    if (!std::isfinite(sigma_hu) || sigma_hu < 0.0 || sigma_hu > 1000.0)
        throw std::invalid_argument("add_ct_noise: sigma must be finite and in [0, 1000] HU, got " + std::to_string(sigma_hu));
    if (sigma_hu == 0.0) return;
    const std::uint64_t key = mix64(seed + golden);
    const std::ptrdiff_t n = std::ptrdiff_t(vol.voxel_count());
    // Each voxel depends only on its own index: any split over threads gives the same bits.
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t idx = 0; idx < n; ++idx) {
        const std::size_t i = std::size_t(idx);
        vol.i16[i] = detail::clamp_hu(double(vol.i16[i]) + sigma_hu * unit_deviate(key, std::uint64_t(idx)));
    }
}

}  // namespace drr::phantom
