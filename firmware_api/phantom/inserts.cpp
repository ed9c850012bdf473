// SPDX-License-Identifier: Apache-2.0
#include "phantom/inserts.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "phantom/grid.hpp"

namespace drr::phantom::detail {

void paint_tube(ct::Volume &vol, const Tube &t, double hu) {
    const auto &o = vol.origin_mm;
    const auto &s = vol.spacing_mm;
    const double lo[3] = {t.lo.x, t.lo.y, t.lo.z}, hi[3] = {t.hi.x, t.hi.y, t.hi.z};
    int first[3], last[3];
    for (int a = 0; a < 3; ++a) {
        // Voxels whose extent (centre +- half a spacing) meets the bounding box; clamped as doubles,
        // so that a box far outside the volume converts to an empty int range, never overflows.
        first[a] = int(std::clamp(std::ceil((lo[a] - o[a]) / s[a] - 0.5), 0.0, double(vol.dims[a])));
        last[a] = int(std::clamp(std::floor((hi[a] - o[a]) / s[a] + 0.5), -1.0, double(vol.dims[a] - 1)));
    }
    constexpr int n = insert_subsamples;
    constexpr double total = double(n * n * n);
    const std::size_t nx = std::size_t(vol.dims[0]), slice = nx * std::size_t(vol.dims[1]);
    for (int k = first[2]; k <= last[2]; ++k)
        for (int j = first[1]; j <= last[1]; ++j)
            for (int i = first[0]; i <= last[0]; ++i) {
                const Vec3 c{o[0] + i * s[0], o[1] + j * s[1], o[2] + k * s[2]};
                int inside = 0;
                for (int qz = 0; qz < n; ++qz)
                    for (int qy = 0; qy < n; ++qy)
                        for (int qx = 0; qx < n; ++qx) {
                            const Vec3 p{c.x + ((qx + 0.5) / n - 0.5) * s[0], c.y + ((qy + 0.5) / n - 0.5) * s[1],
                                         c.z + ((qz + 0.5) / n - 0.5) * s[2]};
                            if (tube_depth(t, p) >= 0.0) ++inside;
                        }
                if (inside == 0) continue;
                const std::size_t idx = std::size_t(k) * slice + std::size_t(j) * nx + std::size_t(i);
                const double f = inside / total;
                vol.i16[idx] = clamp_hu(f * hu + (1.0 - f) * vol.i16[idx]);
            }
}

}  // namespace drr::phantom::detail
