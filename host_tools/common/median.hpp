// SPDX-License-Identifier: Apache-2.0
#pragma once
// The median the tools report timings by (robust to the outliers of a shared machine), and the
// percentiles their error tables give.
#include <algorithm>
#include <stdexcept>
#include <vector>

namespace drr::tools {

// Median of `values` (the mean of the middle two for an even count); throws for none.
inline double median(std::vector<double> values) {
    if (values.empty()) throw std::invalid_argument("median of no values");
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// The q-quantile of `values` (0 <= q <= 1), linear between the order statistics; 0 for none.
inline double percentile(std::vector<double> values, double q) {
    if (values.empty()) return 0.0;
    std::sort(values.begin(), values.end());
    const double at = q * double(values.size() - 1);
    const std::size_t lo = std::size_t(at), hi = std::min(values.size() - 1, lo + 1);
    return values[lo] + (at - double(lo)) * (values[hi] - values[lo]);
}

}  // namespace drr::tools
