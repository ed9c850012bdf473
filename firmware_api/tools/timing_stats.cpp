// SPDX-License-Identifier: Apache-2.0
#include "timing_stats.hpp"

#include <algorithm>
#include <ctime>

namespace drr::timing {

std::int64_t now_ns() {
    timespec t{};
    clock_gettime(CLOCK_MONOTONIC, &t);
    return std::int64_t(t.tv_sec) * 1000000000 + std::int64_t(t.tv_nsec);
}

std::int64_t nearest_rank(const std::int64_t *sorted, std::size_t n, unsigned per_mille) {
    const std::uint64_t rank = (std::uint64_t(per_mille) * n + 999) / 1000;
    return sorted[std::size_t(std::min<std::uint64_t>(n, std::max<std::uint64_t>(1, rank))) - 1];
}

LatencySummary summarize(const std::int64_t *latencies_ns, std::size_t n, std::int64_t *scratch) {
    std::copy(latencies_ns, latencies_ns + n, scratch);
    std::sort(scratch, scratch + n);
    const auto ms = [](std::int64_t ns) { return double(ns) * 1e-6; };
    LatencySummary s;
    s.calls = n;
    s.min_ms = ms(scratch[0]);
    s.median_ms = ms(nearest_rank(scratch, n, 500));
    s.p99_ms = ms(nearest_rank(scratch, n, 990));
    s.p999_ms = ms(nearest_rank(scratch, n, 999));
    s.max_ms = ms(scratch[n - 1]);
    return s;
}

void print_latency_header(std::FILE *to) {
    std::fprintf(to, "%-22s %7s %10s %10s %10s %10s %10s %10s %10s\n", "call (ms)", "calls", "min", "median", "p99",
                 "p99.9", "max", "jitter", "spread");
}

void print_latency_row(std::FILE *to, const char *call, const LatencySummary &s) {
    std::fprintf(to, "%-22s %7zu %10.3f %10.3f %10.3f %10.3f %10.3f %10.3f %10.3f\n", call, s.calls, s.min_ms,
                 s.median_ms, s.p99_ms, s.p999_ms, s.max_ms, s.jitter_ms(), s.spread_ms());
}

}  // namespace drr::timing
