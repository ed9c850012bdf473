// SPDX-License-Identifier: Apache-2.0
#include "common/radiograph_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace drr::tools {

std::vector<float> simulate_radiograph(const std::vector<float> &p, int cols, int rows, double photons,
                                       std::mt19937_64 &random) {
    std::vector<float> out(p.size());
    for (int b = 0; b < rows; ++b)
        for (int a = 0; a < cols; ++a) {
            const double u = (a + 0.5) / cols, v = (b + 0.5) / rows;
            const double gain = 1.0 + 0.08 * std::cos(2.0 * M_PI * (0.7 * u + 0.1)) * std::cos(M_PI * v);
            const double scatter = 0.03 * std::exp(-((u - 0.5) * (u - 0.5) + (v - 0.45) * (v - 0.45)) / 0.1);
            const std::size_t at = std::size_t(b) * cols + a;
            const double intensity = std::exp(-double(p[at])) * gain + scatter;
            const double counts = std::max(1.0, double(std::poisson_distribution<long>(photons * intensity)(random)));
            out[at] = float(1000.0 * -std::log(counts / photons) + 50.0);
        }
    return out;
}

}  // namespace drr::tools
