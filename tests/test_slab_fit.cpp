// SPDX-License-Identifier: Apache-2.0
// Least-squares fitted slab slices (host_tools/common/slab_fit.hpp): a slice that is itself the
// interpolation of known samples gives those samples back; on a step, the fitted samples
// interpolate the fine slice closer (in least squares) than point samples do; samples stay >= 0.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "common/slab_fit.hpp"

using drr::tools::fine_slice_info;
using drr::tools::fit_slice;

namespace {

// A slice of `cols` x `rows` samples 1 mm apart; only s and t matter to the fit.
drr_slab_info slice_info(int cols, int rows) {
    drr_slab_info info{};
    info.u = {0.0, 10.0, 2};
    info.v = {0.0, 10.0, 2};
    info.s = {-5.0, 1.0, cols};
    info.t = {-3.0, 1.0, rows};
    info.value_type = DRR_SLAB_F32;
    return info;
}

// Hat k of half-width r at fine index j (centred on r * (k + 1)).
double hat(int k, int r, int j) { return std::max(0.0, 1.0 - std::abs(double(j - r * (k + 1))) / double(r)); }

// The fine slice that bilinear interpolation of `samples` (cols x rows) gives.
std::vector<float> interpolated(const std::vector<double> &samples, int cols, int rows, int r) {
    const int fs = (cols + 1) * r + 1, ft = (rows + 1) * r + 1;
    std::vector<float> fine(std::size_t(fs) * std::size_t(ft));
    for (int j = 0; j < ft; ++j)
        for (int i = 0; i < fs; ++i) {
            double value = 0.0;
            for (int b = 0; b < rows; ++b)
                for (int a = 0; a < cols; ++a)
                    value += samples[std::size_t(b * cols + a)] * hat(a, r, i) * hat(b, r, j);
            fine[std::size_t(j) * std::size_t(fs) + std::size_t(i)] = float(value);
        }
    return fine;
}

// Sum of squares of (interpolation of `samples`) - fine between the first and the last sample,
// where a light field interpolates.
double misfit(const std::vector<double> &samples, const std::vector<float> &fine, int cols, int rows, int r) {
    const std::vector<float> model = interpolated(samples, cols, rows, r);
    const int fs = (cols + 1) * r + 1;
    double sum = 0.0;
    for (int j = r; j <= rows * r; ++j)
        for (int i = r; i <= cols * r; ++i) {
            const std::size_t at = std::size_t(j * fs + i);
            sum += (double(model[at]) - fine[at]) * (double(model[at]) - fine[at]);
        }
    return sum;
}

}  // namespace

TEST_CASE("Fitted slab slices: the fine slice's own geometry, r times finer with a sample of margin") {
    const drr_slab_info info = slice_info(7, 5);
    const drr_slab_info fine = fine_slice_info(info, 3);
    CHECK(fine.s.count == (7 + 1) * 3 + 1);
    CHECK(fine.t.count == (5 + 1) * 3 + 1);
    CHECK(fine.s.step_mm == doctest::Approx(1.0 / 3.0));
    // Fine index 3 * (k + 1) is sample k: fine index 3 is sample 0.
    CHECK(fine.s.first_mm + 3 * fine.s.step_mm == doctest::Approx(info.s.first_mm));
    CHECK(fine.t.first_mm + 3 * fine.t.step_mm == doctest::Approx(info.t.first_mm));
    CHECK(fine.u.count == info.u.count);
    CHECK(fine.payload_bytes == std::uint64_t(2 * 2 * 25 * 19 * 4));
}

TEST_CASE("Fitted slab slices: the interpolation of known samples gives those samples back") {
    const int cols = 6, rows = 4;
    for (const int r : {2, 3, 4}) {
        CAPTURE(r);
        std::vector<double> samples(std::size_t(cols * rows));
        for (int k = 0; k < cols * rows; ++k) samples[std::size_t(k)] = 1.0 + 0.37 * k + 0.05 * (k % 3) * (k % 5);
        const std::vector<float> fine = interpolated(samples, cols, rows, r);
        std::vector<float> fitted(samples.size(), -1.0f);
        fit_slice(slice_info(cols, rows), r, fine.data(), fitted.data());
        for (std::size_t k = 0; k < samples.size(); ++k) CHECK(fitted[k] == doctest::Approx(samples[k]).epsilon(1e-5));
    }
}

// Line integrals do not fall to 0 beyond the slab's last sample: a constant or a linear slice,
// non-zero up to the fine slice's edges, must come back as it is (the fit once read the margin
// and biased the end samples by 17-24%).
TEST_CASE("Fitted slab slices: a constant and a linear slice come back as they are, ends included") {
    const int cols = 8, rows = 6;
    for (const int r : {2, 3, 4}) {
        CAPTURE(r);
        const int fs = (cols + 1) * r + 1, ft = (rows + 1) * r + 1;
        std::vector<float> constant(std::size_t(fs) * std::size_t(ft), 2.5f), linear(constant.size());
        // Linear in s and t, positive everywhere: 1 + 0.1 s + 0.05 t in sample units.
        for (int j = 0; j < ft; ++j)
            for (int i = 0; i < fs; ++i)
                linear[std::size_t(j * fs + i)] = float(1.0 + 0.1 * (double(i) / r - 1.0) + 0.05 * (double(j) / r - 1.0));
        std::vector<float> fitted(std::size_t(cols * rows));
        fit_slice(slice_info(cols, rows), r, constant.data(), fitted.data());
        for (const float x : fitted) CHECK(x == doctest::Approx(2.5).epsilon(1e-6));
        fit_slice(slice_info(cols, rows), r, linear.data(), fitted.data());
        for (int b = 0; b < rows; ++b)
            for (int a = 0; a < cols; ++a)
                CHECK(fitted[std::size_t(b * cols + a)] == doctest::Approx(1.0 + 0.1 * a + 0.05 * b).epsilon(1e-6));
    }
}

TEST_CASE("Fitted slab slices: on a step they interpolate closer than point samples, and stay >= 0") {
    const int cols = 9, rows = 5, r = 3;
    const int fs = (cols + 1) * r + 1, ft = (rows + 1) * r + 1;
    std::vector<float> fine(std::size_t(fs) * std::size_t(ft));
    // A step between samples along s (a face seen edge-on), on a plateau of 2, with air (0) at
    // the left and a thin bright line that point samples miss.
    for (int j = 0; j < ft; ++j)
        for (int i = 0; i < fs; ++i)
            fine[std::size_t(j * fs + i)] = i < 8 ? 0.0f : (i == 20 ? 6.0f : 2.0f);
    std::vector<float> fitted(std::size_t(cols * rows));
    fit_slice(slice_info(cols, rows), r, fine.data(), fitted.data());
    std::vector<double> fitted_d(fitted.begin(), fitted.end()), point(fitted.size());
    for (int b = 0; b < rows; ++b)
        for (int a = 0; a < cols; ++a) point[std::size_t(b * cols + a)] = fine[std::size_t(r * (b + 1) * fs + r * (a + 1))];
    const double fit_error = misfit(fitted_d, fine, cols, rows, r), point_error = misfit(point, fine, cols, rows, r);
    CHECK(fit_error < 0.9 * point_error);  // measured 0.86: least squares over the whole fine slice
    CHECK(std::all_of(fitted.begin(), fitted.end(), [](float x) { return x >= 0.0f; }));
    // Beside the air, least squares overshoots below 0 and the clamp holds it at 0.
    CHECK(*std::min_element(fitted.begin(), fitted.end()) == 0.0f);
}
