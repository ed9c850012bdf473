// SPDX-License-Identifier: Apache-2.0
// 2 x 2 binning for coarse-to-fine registration: the binned imager's pixel centres are the means
// of the centres of the pixels they bin (even and odd sizes), and a binned image is the mean of
// its four pixels, its mask their conjunction.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "drr/registration/binning.hpp"

using namespace drr;

namespace {

// Centre of pixel (a, b) as drr.h defines it.
void pixel_centre(const ViewDesc &view, double a, double b, double out[3]) {
    for (int i = 0; i < 3; ++i)
        out[i] = view.detector_center_mm[i] + (a - 0.5 * (view.cols - 1)) * view.pixel_mm[0] * view.detector_u[i] +
                 (b - 0.5 * (view.rows - 1)) * view.pixel_mm[1] * view.detector_v[i];
}

ViewDesc oblique_view(int cols, int rows) {
    const double s = std::sqrt(0.5);
    return ViewDesc{{700.0 * s, 0.0, 700.0 * s}, {-300.0 * s, 10.0, -300.0 * s}, {s, 0.0, -s}, {0.0, -1.0, 0.0},
                    {0.8, 1.1},                  cols,
                    rows};
}

}  // namespace

TEST_CASE("Binning: a binned pixel is centred on the mean of its four pixels' centres, even or odd sizes") {
    for (int cols : {8, 9})
        for (int rows : {6, 7}) {
            CAPTURE(cols);
            CAPTURE(rows);
            const ViewDesc fine = oblique_view(cols, rows);
            const ViewDesc coarse = binned_imager(fine);
            CHECK(coarse.cols == cols / 2);
            CHECK(coarse.rows == rows / 2);
            CHECK(coarse.pixel_mm[0] == 2 * fine.pixel_mm[0]);
            CHECK(coarse.pixel_mm[1] == 2 * fine.pixel_mm[1]);
            for (int i = 0; i < 3; ++i) CHECK(coarse.source_mm[i] == fine.source_mm[i]);
            for (int b = 0; b < coarse.rows; ++b)
                for (int a = 0; a < coarse.cols; ++a) {
                    double mean[3] = {0, 0, 0}, at[3], got[3];
                    for (int db = 0; db < 2; ++db)
                        for (int da = 0; da < 2; ++da) {
                            pixel_centre(fine, 2 * a + da, 2 * b + db, at);
                            for (int i = 0; i < 3; ++i) mean[i] += 0.25 * at[i];
                        }
                    pixel_centre(coarse, a, b, got);
                    for (int i = 0; i < 3; ++i) CHECK(got[i] == doctest::Approx(mean[i]).epsilon(1e-12));
                }
        }
}

TEST_CASE("Binning: a binned image is the mean of four pixels (a trailing odd row and column dropped)") {
    const int cols = 5, rows = 3;
    std::vector<float> image(cols * rows);
    for (int i = 0; i < cols * rows; ++i) image[std::size_t(i)] = float(i * i);
    std::vector<uint8_t> mask(cols * rows, 1);
    mask[1 * cols + 2] = 0;  // in the second binned pixel of the first binned row
    std::vector<float> out(2, -1.0f);
    std::vector<uint8_t> out_mask(2, 7);
    bin_image(image.data(), mask.data(), cols, rows, out.data(), out_mask.data());
    CHECK(out[0] == doctest::Approx((0.0 + 1.0 + 25.0 + 36.0) / 4));
    CHECK(out[1] == doctest::Approx((4.0 + 9.0 + 49.0 + 64.0) / 4));
    CHECK(out_mask[0] == 1);
    CHECK(out_mask[1] == 0);
    // Without a mask nothing is written there.
    std::vector<uint8_t> untouched(2, 7);
    bin_image(image.data(), nullptr, cols, rows, out.data(), untouched.data());
    CHECK(untouched[0] == 7);
    // Values near the float maximum do not overflow to infinity.
    std::vector<float> huge(4, 3.0e38f);
    float binned = 0.0f;
    bin_image(huge.data(), nullptr, 2, 2, &binned, nullptr);
    CHECK(binned == doctest::Approx(3.0e38f));
}
