// SPDX-License-Identifier: Apache-2.0
#include "timing_registration.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "timing_stats.hpp"

namespace drr::timing {
namespace {

constexpr double truth_fraction[6] = {0.274, -0.166, 0.122, 0.229, -0.171, 0.113};
// Off the truth by these fractions of the half-widths, (r + k) mod 3 choosing: never a whole
// number of the search's steps (which start at 0.4 half-widths in the default scene).
constexpr double start_offset[3] = {0.37, 0.23, 0.31};
constexpr int start_signs[8][6] = {{1, 1, 1, 1, 1, 1},    {-1, -1, -1, -1, -1, -1}, {1, -1, 1, -1, 1, -1},
                                   {-1, 1, -1, 1, -1, 1}, {1, 1, -1, -1, 1, 1},     {-1, -1, 1, 1, -1, -1},
                                   {1, -1, -1, 1, 1, -1}, {-1, 1, 1, -1, -1, 1}};
constexpr double success_deg = 0.5, success_mm = 0.5;
constexpr int levels = 3, max_evaluations = 1000;

void values(const drr_pose &p, double out[6]) {
    const double v[6] = {p.rx_deg, p.ry_deg, p.rz_deg, p.tx_mm, p.ty_mm, p.tz_mm};
    std::copy(v, v + 6, out);
}

drr_pose pose_of(const double v[6]) { return {v[0], v[1], v[2], v[3], v[4], v[5]}; }

}  // namespace

drr_pose truth_pose(const drr_search_space &s) {
    double p[6];
    for (int k = 0; k < 6; ++k) p[k] = 0.5 * (s.lo[k] + s.hi[k]) + truth_fraction[k] * 0.5 * (s.hi[k] - s.lo[k]);
    return pose_of(p);
}

drr_pose start_pose(const drr_search_space &s, int r) {
    double p[6];
    values(truth_pose(s), p);
    for (int k = 0; k < 6; ++k) p[k] += start_signs[r % 8][k] * start_offset[(r + k) % 3] * 0.5 * (s.hi[k] - s.lo[k]);
    return pose_of(p);
}

drr_register_params register_params(const TimingScene &scene, int32_t method) {
    drr_register_params p;
    std::memset(&p, 0, sizeof p);
    p.struct_size = sizeof p;
    p.measure = DRR_MEASURE_GRADIENT_CORRELATION;
    p.method = method;
    p.views = scene.views;
    p.search = scene.search;
    for (int k = 0; k < 6; ++k) {
        p.initial_step[k] = k < 3 ? 2.0 : 4.0;
        p.final_step[k] = k < 3 ? 0.05 : 0.1;
    }
    p.optimizer = DRR_OPTIMIZER_BEST_NEIGHBOUR;
    p.levels = levels;
    p.firmness = 1;
    p.max_evaluations = max_evaluations;
    return p;
}

RegistrationSummary summarize_registrations(const drr_register_result *results, std::size_t n, const drr_pose &truth,
                                            std::int64_t *scratch) {
    RegistrationSummary s;
    s.calls = int(n);
    double t[6];
    values(truth, t);
    for (std::size_t r = 0; r < n; ++r) {
        double f[6], deg = 0.0, mm = 0.0;
        values(results[r].pose, f);
        for (int k = 0; k < 3; ++k) deg = std::max(deg, std::abs(f[k] - t[k]));
        for (int k = 3; k < 6; ++k) mm = std::max(mm, std::abs(f[k] - t[k]));
        s.worst_deg = std::max(s.worst_deg, deg);
        s.worst_mm = std::max(s.worst_mm, mm);
        s.found += results[r].outcome != DRR_REGISTER_DEGENERATE && deg <= success_deg && mm <= success_mm;
        scratch[r] = results[r].evaluations;
    }
    std::sort(scratch, scratch + n);
    s.median_evaluations = nearest_rank(scratch, n, 500);
    s.max_evaluations = scratch[n - 1];
    return s;
}

void print_registration_line(std::FILE *to, const RegistrationSummary &s) {
    std::fprintf(to,
                 "registration: %d of %d within %g deg and %g mm of the truth on every parameter; largest error %.3f "
                 "deg, %.3f mm; evaluations median %lld, max %lld (gradient correlation, best-neighbour, %d levels, "
                 "starts %g-%g half-widths off the truth)\n",
                 s.found, s.calls, success_deg, success_mm, s.worst_deg, s.worst_mm,
                 static_cast<long long>(s.median_evaluations), static_cast<long long>(s.max_evaluations), levels,
                 start_offset[1], start_offset[0]);
}

}  // namespace drr::timing
