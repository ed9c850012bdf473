#pragma once
// The median the tools report timings by (robust to the outliers of a shared machine).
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

}  // namespace drr::tools
