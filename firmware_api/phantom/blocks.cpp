// SPDX-License-Identifier: Apache-2.0
#include "phantom/blocks.hpp"

#include <cstddef>
#include <cstdint>

#include "phantom/grid.hpp"

namespace drr::phantom {

const std::array<BlockRegion, 3> &block_regions() {
    // Multiples of 8 mm (see blocks.hpp). The bone block sits where a spine would, the lung block
    // to the other side and in front, so both views see two distinct steps.
    static const std::array<BlockRegion, 3> regions{{
        {"body", {-152.0, -200.0, -104.0}, {152.0, 200.0, 104.0}, 0},
        {"bone", {24.0, -120.0, -64.0}, {80.0, 88.0, -16.0}, 1200},
        {"lung", {-112.0, -40.0, -40.0}, {-32.0, 160.0, 72.0}, -700},
    }};
    return regions;
}

ct::Volume make_blocks_phantom(std::array<int, 3> dims, std::array<double, 3> spacing_mm) {
    detail::check_grid("make_blocks_phantom", dims, spacing_mm);
    ct::Volume vol;
    vol.dims = dims;
    vol.spacing_mm = spacing_mm;
    vol.origin_mm = detail::centred_origin(dims, spacing_mm);
    vol.kind = ct::VoxelKind::i16;
    vol.i16.assign(vol.voxel_count(), std::int16_t(-1000));
    const std::size_t nx = std::size_t(dims[0]), slice = nx * std::size_t(dims[1]);
    for (const BlockRegion &region : block_regions()) {
        const detail::IndexRange r = detail::voxels_of({region.lo_mm, region.hi_mm}, dims, spacing_mm, vol.origin_mm);
        for (int k = r.first[2]; k < r.last[2]; ++k)
            for (int j = r.first[1]; j < r.last[1]; ++j)
                for (int i = r.first[0]; i < r.last[0]; ++i)
                    vol.i16[std::size_t(k) * slice + std::size_t(j) * nx + std::size_t(i)] = std::int16_t(region.hu);
    }
    return vol;
}

}  // namespace drr::phantom
