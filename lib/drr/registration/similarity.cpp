// SPDX-License-Identifier: Apache-2.0
#include "drr/registration/similarity.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <omp.h>

namespace drr {
namespace {

int band_count(int rows) { return (rows + similarity_band_rows - 1) / similarity_band_rows; }

// Runs band(thread, first_row, end_row, sums) for every band, dealt round-robin to the threads as
// the renderer deals tiles; each band writes its own similarity_band_values sums.
template <typename Band>
void for_bands(int rows, int threads, double *band_sums, Band band) {
    const int bands = band_count(rows);
    const auto run = [&](int thread, int b) {
        double *sums = band_sums + std::size_t(b) * similarity_band_values;
        for (int k = 0; k < similarity_band_values; ++k) sums[k] = 0.0;
        band(thread, b * similarity_band_rows, std::min(rows, (b + 1) * similarity_band_rows), sums);
    };
    if (threads <= 1) {
        for (int b = 0; b < bands; ++b) run(0, b);
        return;
    }
#pragma omp parallel num_threads(threads)
    {
        const int team = omp_get_num_threads(), thread = omp_get_thread_num();
        for (int b = thread; b < bands; b += team) run(thread, b);
    }
}

// The bands' sums added in band order: the same bits for any thread count.
void add_bands(const double *band_sums, int rows, int count, double *total) {
    for (int k = 0; k < count; ++k) total[k] = 0.0;
    for (int b = 0; b < band_count(rows); ++b)
        for (int k = 0; k < count; ++k) total[k] += band_sums[std::size_t(b) * similarity_band_values + k];
}

inline bool counts(const ImagePair &im, std::size_t at) { return im.mask == nullptr || im.mask[at] != 0; }

// Pearson correlation from centred sums; false when a variance is zero.
bool correlation(double ab, double aa, double bb, double *out) {
    if (!(aa > 0.0) || !(bb > 0.0)) return false;
    const double r = ab / std::sqrt(aa * bb);
    if (!std::isfinite(r)) return false;
    *out = std::max(-1.0, std::min(1.0, r));
    return true;
}

// Two passes (means, then centred sums) rather than one pass of raw moments: images with a large
// offset and a small contrast (a radiograph's flat field) would lose their variance to cancellation.
bool ncc(const ImagePair &im, const SimilarityWorkspace &ws, int threads, double *value) {
    for_bands(im.rows, threads, ws.band_sums, [&](int, int r0, int r1, double *s) {
        for (int y = r0; y < r1; ++y)
            for (int x = 0; x < im.cols; ++x) {
                const std::size_t at = std::size_t(y) * std::size_t(im.cols) + std::size_t(x);
                if (!counts(im, at)) continue;
                s[0] += 1.0;
                s[1] += im.a[at];
                s[2] += im.b[at];
            }
    });
    double first[3];
    add_bands(ws.band_sums, im.rows, 3, first);
    if (first[0] < 2.0) return false;
    const double mean_a = first[1] / first[0], mean_b = first[2] / first[0];
    for_bands(im.rows, threads, ws.band_sums, [&](int, int r0, int r1, double *s) {
        for (int y = r0; y < r1; ++y)
            for (int x = 0; x < im.cols; ++x) {
                const std::size_t at = std::size_t(y) * std::size_t(im.cols) + std::size_t(x);
                if (!counts(im, at)) continue;
                const double da = im.a[at] - mean_a, db = im.b[at] - mean_b;
                s[0] += da * db;
                s[1] += da * da;
                s[2] += db * db;
            }
    });
    double second[3];
    add_bands(ws.band_sums, im.rows, 3, second);
    return correlation(second[0], second[1], second[2], value);
}

// Sobel derivatives along x (columns) and y (rows) at an interior pixel.
inline void sobel(const float *p, int cols, int x, int y, double *gx, double *gy) {
    const float *up = p + std::size_t(y - 1) * std::size_t(cols), *mid = up + cols, *down = mid + cols;
    *gx = (double(up[x + 1]) + 2.0 * double(mid[x + 1]) + double(down[x + 1])) -
          (double(up[x - 1]) + 2.0 * double(mid[x - 1]) + double(down[x - 1]));
    *gy = (double(down[x - 1]) + 2.0 * double(down[x]) + double(down[x + 1])) -
          (double(up[x - 1]) + 2.0 * double(up[x]) + double(up[x + 1]));
}

// Whether the Sobel stencil at interior pixel (x, y) reads only pixels in the mask.
inline bool stencil_counts(const ImagePair &im, int x, int y) {
    if (im.mask == nullptr) return true;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
            if (im.mask[std::size_t(y + dy) * std::size_t(im.cols) + std::size_t(x + dx)] == 0) return false;
    return true;
}

// Sums of the Sobel derivatives of `p` over all interior pixels, from its border alone: a
// difference summed along a row (or column) telescopes, Sum_x (p[x + 1] - p[x - 1]) =
// p[c - 1] + p[c - 2] - p[0] - p[1]. O(rows + cols), in a fixed order.
void sobel_sums(const float *p, int cols, int rows, double *sum_x, double *sum_y) {
    const auto at = [p, cols](int x, int y) { return double(p[std::size_t(y) * std::size_t(cols) + std::size_t(x)]); };
    const double weight[3] = {1.0, 2.0, 1.0};
    double sx = 0.0, sy = 0.0;
    for (int y = 1; y < rows - 1; ++y)
        for (int d = -1; d <= 1; ++d)
            sx += weight[d + 1] * (at(cols - 1, y + d) + at(cols - 2, y + d) - at(0, y + d) - at(1, y + d));
    for (int x = 1; x < cols - 1; ++x)
        for (int d = -1; d <= 1; ++d)
            sy += weight[d + 1] * (at(x + d, rows - 1) + at(x + d, rows - 2) - at(x + d, 0) - at(x + d, 1));
    *sum_x = sx;
    *sum_y = sy;
}

// Gradient correlation: the mean of the correlations of the x and of the y derivatives, over the
// interior pixels whose whole Sobel stencil is in the mask. Centred sums, as for NCC: a
// derivative can carry a large mean too (an intensity ramp: heel effect, wedge, body edge). The
// means come from a first pass with a mask, and without one from the border alone (telescoping),
// so that an unmasked image costs one pass over its pixels.
bool gradient_correlation(const ImagePair &im, const SimilarityWorkspace &ws, int threads, double *value) {
    if (im.cols < 3 || im.rows < 3) return false;
    const auto each = [&](int r0, int r1, auto use) {
        for (int y = std::max(r0, 1); y < std::min(r1, im.rows - 1); ++y)
            for (int x = 1; x < im.cols - 1; ++x) {
                if (!stencil_counts(im, x, y)) continue;
                double g[4];
                sobel(im.a, im.cols, x, y, &g[0], &g[1]);
                if (im.b_gradients != nullptr) {
                    const std::size_t at = std::size_t(y) * std::size_t(im.cols) + std::size_t(x);
                    const std::size_t plane = std::size_t(im.cols) * std::size_t(im.rows);
                    g[2] = im.b_gradients[at];
                    g[3] = im.b_gradients[plane + at];
                } else {
                    sobel(im.b, im.cols, x, y, &g[2], &g[3]);
                }
                use(g);
            }
    };
    double n, mean[4];
    if (im.mask == nullptr) {
        n = double(im.cols - 2) * double(im.rows - 2);
        double sums[4];
        sobel_sums(im.a, im.cols, im.rows, &sums[0], &sums[1]);
        sobel_sums(im.b, im.cols, im.rows, &sums[2], &sums[3]);
        for (int k = 0; k < 4; ++k) mean[k] = sums[k] / n;
    } else {
        for_bands(im.rows, threads, ws.band_sums, [&](int, int r0, int r1, double *s) {
            each(r0, r1, [s](const double *g) {
                s[0] += 1.0;
                for (int k = 0; k < 4; ++k) s[1 + k] += g[k];
            });
        });
        double first[5];
        add_bands(ws.band_sums, im.rows, 5, first);
        n = first[0];
        for (int k = 0; k < 4; ++k) mean[k] = n > 0.0 ? first[1 + k] / n : 0.0;
    }
    if (n < 2.0) return false;
    for_bands(im.rows, threads, ws.band_sums, [&](int, int r0, int r1, double *s) {
        each(r0, r1, [s, &mean](const double *g) {
            const double ax = g[0] - mean[0], ay = g[1] - mean[1], bx = g[2] - mean[2], by = g[3] - mean[3];
            s[0] += ax * bx;
            s[1] += ax * ax;
            s[2] += bx * bx;
            s[3] += ay * by;
            s[4] += ay * ay;
            s[5] += by * by;
        });
    });
    double second[6];
    add_bands(ws.band_sums, im.rows, 6, second);
    double along_x, along_y;
    if (!correlation(second[0], second[1], second[2], &along_x) ||
        !correlation(second[3], second[4], second[5], &along_y))
        return false;
    *value = 0.5 * (along_x + along_y);
    return true;
}

// Counts pixels into per-thread histograms of `cells` integers (zeroed first): add(h, a, b)
// for each counted pixel, h its thread's histogram; then adds every thread's counts into the
// first histogram. Integer sums: the same counts for any thread count and order.
template <typename Add>
void count_pixels(const ImagePair &im, const SimilarityWorkspace &ws, int threads, std::size_t cells, Add add) {
    const int team = threads <= 1 ? 1 : threads;
    std::memset(ws.histograms, 0, std::size_t(team) * cells * sizeof(std::uint32_t));
    for_bands(im.rows, threads, ws.band_sums, [&](int thread, int r0, int r1, double *) {
        std::uint32_t *h = ws.histograms + std::size_t(thread) * cells;
        for (int y = r0; y < r1; ++y)
            for (int x = 0; x < im.cols; ++x) {
                const std::size_t at = std::size_t(y) * std::size_t(im.cols) + std::size_t(x);
                if (counts(im, at)) add(h, double(im.a[at]), double(im.b[at]));
            }
    });
    for (int t = 1; t < team; ++t)
        for (std::size_t c = 0; c < cells; ++c) ws.histograms[c] += ws.histograms[std::size_t(t) * cells + c];
}

// Mutual information of the joint histogram of bins x bins equal-width bins spanning each image's
// range over the mask. Counts are integers: adding the threads' histograms in any order gives the
// same counts, and the sum over bins runs in a fixed order.
bool mutual_information(const ImagePair &im, const SimilarityWorkspace &ws, int threads, double *value) {
    const int bins = ws.bins;
    if (bins < min_histogram_bins || bins > max_histogram_bins) return false;
    for_bands(im.rows, threads, ws.band_sums, [&](int, int r0, int r1, double *s) {
        s[1] = s[3] = HUGE_VAL;
        s[2] = s[4] = -HUGE_VAL;
        for (int y = r0; y < r1; ++y)
            for (int x = 0; x < im.cols; ++x) {
                const std::size_t at = std::size_t(y) * std::size_t(im.cols) + std::size_t(x);
                if (!counts(im, at)) continue;
                s[0] += 1.0;
                s[1] = std::min(s[1], double(im.a[at]));
                s[2] = std::max(s[2], double(im.a[at]));
                s[3] = std::min(s[3], double(im.b[at]));
                s[4] = std::max(s[4], double(im.b[at]));
            }
    });
    double n = 0, low_a = HUGE_VAL, high_a = -HUGE_VAL, low_b = HUGE_VAL, high_b = -HUGE_VAL;
    for (int b = 0; b < band_count(im.rows); ++b) {
        const double *s = ws.band_sums + std::size_t(b) * similarity_band_values;
        n += s[0];
        low_a = std::min(low_a, s[1]);
        high_a = std::max(high_a, s[2]);
        low_b = std::min(low_b, s[3]);
        high_b = std::max(high_b, s[4]);
    }
    if (n < 2.0 || !(high_a > low_a) || !(high_b > low_b)) return false;
    // Values are finite (the caller checks), so t is in [0, count]; the guard keeps a NaN that
    // slipped through out of the conversion, which would index anywhere.
    const auto bin_of = [](double t, int count) {
        return t >= 0.0 ? std::min(count - 1, int(std::min(t, double(count)))) : 0;
    };
    const std::size_t cells = std::size_t(bins) * std::size_t(bins);

    // The bins span each image's 0.5 to 99.5 percentile, not its min to max: one hot or dead
    // detector pixel would otherwise squeeze every other pixel into a few bins. The percentiles
    // come from fine histograms of bins^2 / 2 cells per image (integer counts, in the same
    // memory), refined while the range found covers under a quarter of the cells (an outlier
    // far out), at most 3 times: a bounded number of passes.
    const int fine = int(cells / 2);
    const auto refine = [&](double *la, double *ha, double *lb, double *hb) {
        const double fine_a = double(fine) / (*ha - *la), fine_b = double(fine) / (*hb - *lb);
        const double from_a = *la, from_b = *lb;
        count_pixels(im, ws, threads, cells, [&](std::uint32_t *h, double a, double b) {
            ++h[bin_of((a - from_a) * fine_a, fine)];
            ++h[std::size_t(fine) + std::size_t(bin_of((b - from_b) * fine_b, fine))];
        });
        // Narrows [low, high] to the cells holding the middle 99% of the counts; true when that
        // is a quarter of the cells or more (fine enough).
        const auto narrow = [&](const std::uint32_t *h, double *low, double *high) {
            const double width = (*high - *low) / double(fine), tail = 0.005 * n;
            double below = 0.0, above = 0.0;
            int first = 0, last = fine - 1;
            while (first < fine - 1 && below + h[first] <= tail) below += h[first++];
            while (last > first && above + h[last] <= tail) above += h[last--];
            const double from = *low;
            *low = from + double(first) * width;
            *high = from + double(last + 1) * width;
            return last - first + 1 >= fine / 4;
        };
        const bool a_done = narrow(ws.histograms, la, ha);
        const bool b_done = narrow(ws.histograms + fine, lb, hb);
        return a_done && b_done;
    };
    for (int level = 0; level < 3; ++level)
        if (refine(&low_a, &high_a, &low_b, &high_b) || !(high_a > low_a) || !(high_b > low_b)) break;
    if (!(high_a > low_a) || !(high_b > low_b)) return false;
    const double per_a = double(bins) / (high_a - low_a), per_b = double(bins) / (high_b - low_b);
    // Values beyond the percentiles go to the end bins.
    const auto bin = [bins, &bin_of](double t) { return bin_of(t, bins); };
    count_pixels(im, ws, threads, cells, [&](std::uint32_t *h, double a, double b) {
        ++h[std::size_t(bin((a - low_a) * per_a)) * std::size_t(bins) + std::size_t(bin((b - low_b) * per_b))];
    });
    const std::uint32_t *joint = ws.histograms;
    std::uint64_t along_a[max_histogram_bins] = {}, along_b[max_histogram_bins] = {};
    for (int i = 0; i < bins; ++i)
        for (int j = 0; j < bins; ++j) {
            along_a[i] += joint[std::size_t(i) * std::size_t(bins) + std::size_t(j)];
            along_b[j] += joint[std::size_t(i) * std::size_t(bins) + std::size_t(j)];
        }
    double mi = 0.0;
    for (int i = 0; i < bins; ++i)
        for (int j = 0; j < bins; ++j) {
            const double c = joint[std::size_t(i) * std::size_t(bins) + std::size_t(j)];
            if (c > 0.0) mi += c * std::log(c * n / (double(along_a[i]) * double(along_b[j])));
        }
    mi /= n;
    if (!std::isfinite(mi)) return false;
    *value = mi;
    return true;
}

}  // namespace

void sobel_image(const float *image, int cols, int rows, float *gx, float *gy) {
    for (int y = 0; y < rows; ++y)
        for (int x = 0; x < cols; ++x) {
            const std::size_t at = std::size_t(y) * std::size_t(cols) + std::size_t(x);
            double dx = 0.0, dy = 0.0;
            if (x > 0 && y > 0 && x < cols - 1 && y < rows - 1) sobel(image, cols, x, y, &dx, &dy);
            gx[at] = float(dx);
            gy[at] = float(dy);
        }
}

std::size_t similarity_band_bytes(int max_rows) {
    return std::size_t(band_count(max_rows)) * similarity_band_values * sizeof(double);
}

std::size_t similarity_histogram_bytes(int threads, int bins) {
    return std::size_t(threads) * std::size_t(bins) * std::size_t(bins) * sizeof(std::uint32_t);
}

bool similarity(Measure measure, const ImagePair &images, const SimilarityWorkspace &ws, int threads, double *value) {
    if (images.a == nullptr || images.b == nullptr || images.cols < 1 || images.rows < 1 || value == nullptr)
        return false;
    switch (measure) {
        case Measure::ncc: return ncc(images, ws, threads, value);
        case Measure::gradient_correlation: return gradient_correlation(images, ws, threads, value);
        case Measure::mutual_information: return mutual_information(images, ws, threads, value);
    }
    return false;
}

}  // namespace drr
