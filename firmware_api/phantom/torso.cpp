// SPDX-License-Identifier: Apache-2.0
#include "phantom/torso.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "phantom/chest_model.hpp"

namespace drr::phantom {

namespace {

using detail::ChestModel;
using detail::Sample;
using detail::Tissue;
using detail::Vec3;

void check_grid(const std::array<int, 3> &dims, const std::array<double, 3> &spacing_mm) {
    static const char *axis = "xyz";
    double count = 1.0;
    for (int a = 0; a < 3; ++a) {
        if (dims[a] < 1)
            throw std::invalid_argument(std::string("make_torso: dims along ") + axis[a] + " must be >= 1, got " +
                                        std::to_string(dims[a]));
        if (!std::isfinite(spacing_mm[a]) || spacing_mm[a] <= 0.0)
            throw std::invalid_argument(std::string("make_torso: spacing along ") + axis[a] +
                                        " must be finite and > 0 mm, got " + std::to_string(spacing_mm[a]));
        count *= dims[a];
    }
    if (count > double(1u << 30))
        throw std::invalid_argument("make_torso: more than 2^30 voxels requested");
}

std::int16_t to_hu(double hu) {
    // Everything the model makes lies in [-1000, 800]; clamp anyway so int16 can never wrap.
    const long v = std::lround(hu);
    return std::int16_t(v < -32768 ? -32768 : v > 32767 ? 32767 : v);
}

}  // namespace

ct::Volume make_torso(std::array<int, 3> dims, std::array<double, 3> spacing_mm) {
    check_grid(dims, spacing_mm);
    ct::Volume vol;
    vol.dims = dims;
    vol.spacing_mm = spacing_mm;
    for (int a = 0; a < 3; ++a) vol.origin_mm[a] = -0.5 * double(dims[a] - 1) * spacing_mm[a];
    vol.kind = ct::VoxelKind::i16;
    vol.i16.assign(vol.voxel_count(), 0);

    const ChestModel model;
    const std::size_t nx = std::size_t(dims[0]), ny = std::size_t(dims[1]);
    const std::size_t slice = nx * ny;
    const auto &o = vol.origin_mm;
    const auto &s = spacing_mm;
    // Sub-samples lie a quarter voxel off the centre; half a voxel of margin covers them.
    const double margin = 0.5 * std::max(s[1], s[2]);
    std::vector<Tissue> tissue(vol.voxel_count());

    // Pass 1: the tissue and HU at every voxel centre. Every voxel depends only on its own
    // position, so any split of the k slices over threads gives the same bits.
#pragma omp parallel
    {
        std::vector<std::uint16_t> ids;
#pragma omp for schedule(static)
        for (int k = 0; k < dims[2]; ++k) {
            const double z = o[2] + k * s[2];
            for (int j = 0; j < dims[1]; ++j) {
                const double y = o[1] + j * s[1];
                model.vessels_near_row(y, z, margin, ids);
                const std::size_t row = std::size_t(k) * slice + std::size_t(j) * nx;
                for (int i = 0; i < dims[0]; ++i) {
                    const Sample smp = model.at({o[0] + i * s[0], y, z}, ids);
                    tissue[row + std::size_t(i)] = smp.tissue;
                    vol.i16[row + std::size_t(i)] = to_hu(smp.hu);
                }
            }
        }
    }

    // Pass 2: partial volume. Where a face neighbour has another tissue, the voxel becomes the
    // mean of 2x2x2 sub-samples. Reads only pass-1 tissues, writes only its own voxel: still
    // independent of the thread count.
#pragma omp parallel
    {
        std::vector<std::uint16_t> ids;
#pragma omp for schedule(static)
        for (int k = 0; k < dims[2]; ++k) {
            const double z = o[2] + k * s[2];
            for (int j = 0; j < dims[1]; ++j) {
                const double y = o[1] + j * s[1];
                bool have_ids = false;
                const std::size_t row = std::size_t(k) * slice + std::size_t(j) * nx;
                for (int i = 0; i < dims[0]; ++i) {
                    const std::size_t idx = row + std::size_t(i);
                    const Tissue t = tissue[idx];
                    const bool boundary = (i > 0 && tissue[idx - 1] != t) || (i + 1 < dims[0] && tissue[idx + 1] != t) ||
                                          (j > 0 && tissue[idx - nx] != t) || (j + 1 < dims[1] && tissue[idx + nx] != t) ||
                                          (k > 0 && tissue[idx - slice] != t) ||
                                          (k + 1 < dims[2] && tissue[idx + slice] != t);
                    if (!boundary) continue;
                    if (!have_ids) {
                        model.vessels_near_row(y, z, margin, ids);
                        have_ids = true;
                    }
                    const double x = o[0] + i * s[0];
                    double sum = 0.0;
                    for (int c = 0; c < 8; ++c) {
                        const Vec3 p{x + ((c & 1) ? 0.25 : -0.25) * s[0], y + ((c & 2) ? 0.25 : -0.25) * s[1],
                                     z + ((c & 4) ? 0.25 : -0.25) * s[2]};
                        sum += model.at(p, ids).hu;
                    }
                    vol.i16[idx] = to_hu(sum / 8.0);
                }
            }
        }
    }
    return vol;
}

}  // namespace drr::phantom
