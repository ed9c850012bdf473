// SPDX-License-Identifier: Apache-2.0
// Similarity measures on cases with known answers: identical images, affine intensity changes,
// shifts, masks, closed forms, undefined inputs, and the same bits for any thread count.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "drr/registration/similarity.hpp"

using namespace drr;

namespace {

// Workspace for images of up to `rows` rows and `threads` threads, owning its memory.
struct Workspace {
    std::vector<double> bands;
    std::vector<std::uint32_t> histograms;
    SimilarityWorkspace ws;

    Workspace(int rows, int threads, int bins)
        : bands(similarity_band_bytes(rows) / sizeof(double)),
          histograms(similarity_histogram_bytes(threads, bins) / sizeof(std::uint32_t)) {
        ws.band_sums = bands.data();
        ws.histograms = histograms.data();
        ws.bins = bins;
    }
};

// A smooth image with structure on several scales.
std::vector<float> smooth_image(int cols, int rows, double shift_x = 0.0) {
    std::vector<float> image(std::size_t(cols) * rows);
    for (int y = 0; y < rows; ++y)
        for (int x = 0; x < cols; ++x) {
            const double u = (x - shift_x) / cols, v = double(y) / rows;
            image[std::size_t(y) * cols + x] =
                float(2.0 + std::sin(7.0 * u) * std::cos(5.0 * v) +
                      0.5 * std::exp(-40.0 * ((u - 0.4) * (u - 0.4) + (v - 0.6) * (v - 0.6))));
        }
    return image;
}

double measure(Measure m, const std::vector<float> &a, const std::vector<float> &b, int cols, int rows, int threads = 1,
               const std::vector<std::uint8_t> *mask = nullptr, int bins = 32) {
    Workspace w(rows, threads, bins);
    double value = -99.0;
    const ImagePair images{a.data(), b.data(), mask ? mask->data() : nullptr, cols, rows};
    REQUIRE(similarity(m, images, w.ws, threads, &value));
    return value;
}

bool defined(Measure m, const std::vector<float> &a, const std::vector<float> &b, int cols, int rows,
             const std::vector<std::uint8_t> *mask = nullptr) {
    Workspace w(rows, 2, 16);
    double value = -99.0;
    const bool ok =
        similarity(m, ImagePair{a.data(), b.data(), mask ? mask->data() : nullptr, cols, rows}, w.ws, 2, &value);
    if (!ok) CHECK(value == -99.0);  // untouched
    return ok;
}

constexpr Measure all_measures[] = {Measure::ncc, Measure::gradient_correlation, Measure::mutual_information};

}  // namespace

TEST_CASE("Similarity: identical images correlate perfectly, affine intensity changes keep the measures") {
    const int cols = 40, rows = 33;
    const std::vector<float> a = smooth_image(cols, rows);
    std::vector<float> brighter(a.size()), inverted(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        brighter[i] = 3.0f * a[i] + 7.0f;
        inverted[i] = 1.0f - 2.0f * a[i];
    }
    CHECK(measure(Measure::ncc, a, a, cols, rows) == doctest::Approx(1.0).epsilon(1e-12));
    CHECK(measure(Measure::gradient_correlation, a, a, cols, rows) == doctest::Approx(1.0).epsilon(1e-12));
    CHECK(measure(Measure::ncc, a, brighter, cols, rows) == doctest::Approx(1.0).epsilon(1e-6));
    CHECK(measure(Measure::gradient_correlation, a, brighter, cols, rows) == doctest::Approx(1.0).epsilon(1e-6));
    CHECK(measure(Measure::ncc, a, inverted, cols, rows) == doctest::Approx(-1.0).epsilon(1e-6));
    CHECK(measure(Measure::gradient_correlation, a, inverted, cols, rows) == doctest::Approx(-1.0).epsilon(1e-6));
    // Mutual information sees only which pixels share a bin: an affine map (either sign) moves the
    // bins with the values, so it equals the image's own (its entropy), up to pixels on bin edges.
    const double self = measure(Measure::mutual_information, a, a, cols, rows);
    CHECK(measure(Measure::mutual_information, a, brighter, cols, rows) == doctest::Approx(self).epsilon(1e-2));
    CHECK(measure(Measure::mutual_information, a, inverted, cols, rows) == doctest::Approx(self).epsilon(1e-2));
}

TEST_CASE("Similarity: each measure falls as one image is shifted against the other") {
    const int cols = 64, rows = 48;
    const std::vector<float> a = smooth_image(cols, rows);
    for (Measure m : all_measures) {
        CAPTURE(int(m));
        double previous = measure(m, a, a, cols, rows);
        for (double shift : {1.0, 2.0, 4.0}) {
            const double now = measure(m, a, smooth_image(cols, rows, shift), cols, rows);
            CHECK(now < previous);
            previous = now;
        }
    }
}

TEST_CASE("Similarity: closed forms of the correlation and of the mutual information") {
    // Pearson's r of (1, 2, 3, 4) and (2, 4, 5, 9): centred (-1.5, -0.5, 0.5, 1.5) and
    // (-3, -1, 0, 4), so r = 11 / sqrt(5 * 26).
    const std::vector<float> a{1, 2, 3, 4}, b{2, 4, 5, 9};
    CHECK(measure(Measure::ncc, a, b, 4, 1) == doctest::Approx(11.0 / std::sqrt(5.0 * 26.0)).epsilon(1e-14));
    // Two halves: identical two-valued images share log 2 of information, independent ones none.
    const int side = 8;
    std::vector<float> columns(side * side), rows_(side * side);
    for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x) {
            columns[std::size_t(y) * side + x] = float(x % 2);
            rows_[std::size_t(y) * side + x] = float(y % 2);
        }
    CHECK(measure(Measure::mutual_information, columns, columns, side, side, 1, nullptr, 2) ==
          doctest::Approx(std::log(2.0)).epsilon(1e-14));
    CHECK(measure(Measure::mutual_information, columns, rows_, side, side, 1, nullptr, 2) == 0.0);
}

TEST_CASE("Similarity: the mask leaves pixels out") {
    const int cols = 40, rows = 30;
    const std::vector<float> a = smooth_image(cols, rows);
    std::vector<float> b = a;
    std::vector<std::uint8_t> mask(a.size(), 1);
    // A corrupted corner (a collimator edge, say), masked out exactly: gradient correlation leaves
    // out the pixels whose Sobel stencil reaches into it by itself.
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 10; ++x) {
            b[std::size_t(y) * cols + x] = 50.0f * float((x * 7 + y * 3) % 5);
            mask[std::size_t(y) * cols + x] = 0;
        }
    for (Measure m : all_measures) {
        CAPTURE(int(m));
        CHECK(measure(m, a, b, cols, rows, 2, &mask) ==
              doctest::Approx(measure(m, a, a, cols, rows, 2, &mask)).epsilon(1e-12));
        CHECK(measure(m, a, b, cols, rows) < measure(m, a, a, cols, rows) - 0.05);
    }
}

TEST_CASE("Similarity: constant images, empty masks and tiny images are undefined, not a number") {
    const int cols = 20, rows = 12;
    const std::vector<float> a = smooth_image(cols, rows), flat(a.size(), 3.5f);
    const std::vector<std::uint8_t> none(a.size(), 0);
    std::vector<std::uint8_t> one(a.size(), 0);
    one[5 * cols + 5] = 1;
    for (Measure m : all_measures) {
        CAPTURE(int(m));
        CHECK(defined(m, a, a, cols, rows));
        CHECK_FALSE(defined(m, a, flat, cols, rows));
        CHECK_FALSE(defined(m, flat, a, cols, rows));
        CHECK_FALSE(defined(m, a, a, cols, rows, &none));
        CHECK_FALSE(defined(m, a, a, cols, rows, &one));
    }
    CHECK_FALSE(defined(Measure::gradient_correlation, a, a, 2, 6));  // no interior pixel
    Workspace w(rows, 1, 1);
    double value = 0;
    CHECK_FALSE(
        similarity(Measure::mutual_information, ImagePair{a.data(), a.data(), nullptr, cols, rows}, w.ws, 1, &value));
}

TEST_CASE("Similarity: the same bits for 1, 2 and 3 threads") {
    const int cols = 53, rows = 101;  // bands of 8 rows that do not divide the image
    std::mt19937 rng(3);
    std::normal_distribution<float> noise(0.0f, 0.2f);
    const std::vector<float> a = smooth_image(cols, rows);
    std::vector<float> b = smooth_image(cols, rows, 1.5);
    for (float &x : b) x += noise(rng);
    // A mask with a hole and a ragged edge: it cuts bands and Sobel stencils alike.
    std::vector<std::uint8_t> mask(a.size(), 1);
    for (int y = 0; y < rows; ++y)
        for (int x = 0; x < cols; ++x)
            if ((x >= 10 && x < 22 && y >= 30 && y < 61) || x > 45 + (y % 5)) mask[std::size_t(y) * cols + x] = 0;
    for (Measure m : all_measures) {
        CAPTURE(int(m));
        const double one = measure(m, a, b, cols, rows, 1, &mask, 64);
        for (int threads : {2, 3}) {
            const double many = measure(m, a, b, cols, rows, threads, &mask, 64);
            CHECK(std::memcmp(&one, &many, sizeof one) == 0);
        }
    }
}

TEST_CASE("Similarity: gradient correlation keeps its precision under a steep intensity ramp") {
    // Derivatives with a large mean and a tiny spread (a ramp of 1000 per pixel plus texture of a
    // few float ulps): raw moments would cancel it all away. The reference is the two-pass
    // correlation in long double of the same Sobel derivatives.
    const int cols = 4000, rows = 3;
    std::vector<float> a(std::size_t(cols) * rows), b(a.size());
    std::mt19937 rng(9);
    std::uniform_int_distribution<int> ulps(0, 4);
    for (std::vector<float> *image : {&a, &b})
        for (int y = 0; y < rows; ++y)
            for (int x = 0; x < cols; ++x) {
                float v = 1000.0f * float(x);
                for (int k = ulps(rng); k > 0; --k) v = std::nextafter(v, 1e30f);
                (*image)[std::size_t(y) * cols + x] = v;
            }
    // Row 1 is the only interior row: the Sobel x and y derivatives there, in long double.
    const auto derivative = [&](const std::vector<float> &p, int x, bool along_x) {
        const auto at = [&](int xx, int yy) { return (long double)p[std::size_t(yy) * cols + xx]; };
        if (along_x)
            return (at(x + 1, 0) + 2 * at(x + 1, 1) + at(x + 1, 2)) - (at(x - 1, 0) + 2 * at(x - 1, 1) + at(x - 1, 2));
        return (at(x - 1, 2) + 2 * at(x, 2) + at(x + 1, 2)) - (at(x - 1, 0) + 2 * at(x, 0) + at(x + 1, 0));
    };
    const auto correlation = [&](bool along_x) {
        long double ma = 0, mb = 0;
        for (int x = 1; x < cols - 1; ++x) ma += derivative(a, x, along_x), mb += derivative(b, x, along_x);
        ma /= cols - 2;
        mb /= cols - 2;
        long double ab = 0, aa = 0, bb = 0;
        for (int x = 1; x < cols - 1; ++x) {
            const long double da = derivative(a, x, along_x) - ma, db = derivative(b, x, along_x) - mb;
            ab += da * db;
            aa += da * da;
            bb += db * db;
        }
        return double(ab / std::sqrt(aa * bb));
    };
    const double expected = 0.5 * (correlation(true) + correlation(false));
    Workspace w(rows, 1, 0);
    double value = 0;
    REQUIRE(
        similarity(Measure::gradient_correlation, ImagePair{a.data(), b.data(), nullptr, cols, rows}, w.ws, 1, &value));
    CHECK(value == doctest::Approx(expected).epsilon(1e-9));
    // With a mask (the means then come from a first pass) the same.
    const std::vector<std::uint8_t> all(a.size(), 1);
    REQUIRE(similarity(Measure::gradient_correlation, ImagePair{a.data(), b.data(), all.data(), cols, rows}, w.ws, 1,
                       &value));
    CHECK(value == doctest::Approx(expected).epsilon(1e-9));
}

TEST_CASE("Similarity: one hot pixel does not squeeze mutual information's bins") {
    // Bins spanning min..max would put every pixel but the hot one (a flat-panel defect) into the
    // lowest bin; the 0.5-99.5 percentile range leaves the measure as it was.
    const int cols = 64, rows = 48;
    const std::vector<float> a = smooth_image(cols, rows);
    std::vector<float> hot = a;
    hot[std::size_t(20) * cols + 30] = 1.0e4f;
    const double clean = measure(Measure::mutual_information, a, a, cols, rows);
    const double with_hot = measure(Measure::mutual_information, a, hot, cols, rows);
    CHECK(with_hot > 0.95 * clean);
    CHECK(with_hot <= clean + 1e-12);
}

TEST_CASE("Similarity: gradient correlation from precomputed radiograph derivatives matches the direct one") {
    const int cols = 53, rows = 41;
    const std::vector<float> a = smooth_image(cols, rows), b = smooth_image(cols, rows, 2.5);
    std::vector<float> derivatives(2 * a.size());
    sobel_image(b.data(), cols, rows, derivatives.data(), derivatives.data() + b.size());
    std::vector<std::uint8_t> mask(a.size(), 1);
    for (int x = 0; x < 12; ++x) mask[std::size_t(20) * cols + x] = 0;
    const std::vector<std::uint8_t> *masks[2] = {nullptr, &mask};
    for (const std::vector<std::uint8_t> *m : masks) {
        Workspace w(rows, 2, 0);
        ImagePair pair{a.data(), b.data(), m ? m->data() : nullptr, cols, rows};
        double direct = 0, cached = 0;
        REQUIRE(similarity(Measure::gradient_correlation, pair, w.ws, 2, &direct));
        pair.b_gradients = derivatives.data();
        REQUIRE(similarity(Measure::gradient_correlation, pair, w.ws, 2, &cached));
        // The cache holds the derivatives as floats: equal to float rounding.
        CHECK(cached == doctest::Approx(direct).epsilon(1e-6));
        CHECK(direct < 0.999);  // the images differ: the test compares something
    }
}
