// SPDX-License-Identifier: Apache-2.0
#pragma once
// Latencies: the monotonic clock, nearest-rank percentiles and the report's table rows.
#include <cstddef>
#include <cstdint>
#include <cstdio>

namespace drr::timing {

// CLOCK_MONOTONIC in nanoseconds.
std::int64_t now_ns();

struct LatencySummary {
    std::size_t calls = 0;
    double min_ms = 0, median_ms = 0, p99_ms = 0, p999_ms = 0, max_ms = 0;
    double jitter_ms() const { return p999_ms - median_ms; }  // p99.9 - median
    double spread_ms() const { return max_ms - min_ms; }      // max - min
};

// The nearest-rank percentile of n >= 1 sorted values, per mille (500: the median, 999: p99.9): the
// value of rank ceil(per_mille / 1000 * n), counted in integers.
std::int64_t nearest_rank(const std::int64_t *sorted, std::size_t n, unsigned per_mille);

// Summarises n >= 1 latencies (ns); `scratch` (n values) receives their sorted copy.
LatencySummary summarize(const std::int64_t *latencies_ns, std::size_t n, std::int64_t *scratch);

// The table's header and one row per call kind, in ms with microsecond resolution.
void print_latency_header(std::FILE *to);
void print_latency_row(std::FILE *to, const char *call, const LatencySummary &s);

}  // namespace drr::timing
