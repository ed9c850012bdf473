// SPDX-License-Identifier: Apache-2.0
#pragma once
// How alike a DRR and a radiograph are: normalised cross-correlation, gradient correlation and
// mutual information, all "higher is better". Each is a fixed sequence of passes over bands of
// rows: every band's partial result is computed by one thread alone and the bands are combined
// in band order (or, for histogram counts, added as integers), so the value is bitwise the same
// for any thread count. Nothing is allocated: the caller hands in a workspace of
// similarity_workspace_bytes().
#include <cstddef>
#include <cstdint>

namespace drr {

enum class Measure : std::int32_t { ncc = 1, gradient_correlation = 2, mutual_information = 3 };

// Rows per band: the unit of work and of deterministic summation.
inline constexpr int similarity_band_rows = 8;
inline constexpr int min_histogram_bins = 2;
inline constexpr int max_histogram_bins = 256;

// Two images of cols x rows floats, row-major, and an optional mask (nonzero: the pixel counts).
struct ImagePair {
    const float *a = nullptr;
    const float *b = nullptr;
    const std::uint8_t *mask = nullptr;  // nullptr: every pixel; gradient correlation counts a pixel
                                         // only when its whole 3 x 3 Sobel stencil is in the mask
    int cols = 0;
    int rows = 0;
    // Optional, for gradient correlation: b's Sobel x derivatives at every pixel (cols x rows,
    // the interior ones used), then its y derivatives, as sobel_image() makes them: a radiograph
    // registered against many DRRs needs its own derivatives once.
    const float *b_gradients = nullptr;
};

// The Sobel x and y derivatives of a cols x rows image at its interior pixels (0 on the border).
void sobel_image(const float *image, int cols, int rows, float *gx, float *gy);

// Caller memory for one measure at a time: per band partial sums, and per thread a joint
// histogram of bins x bins counts (mutual information only; bins 0 leaves it out).
struct SimilarityWorkspace {
    double *band_sums = nullptr;          // similarity_band_values doubles per band
    std::uint32_t *histograms = nullptr;  // threads x bins x bins
    int bins = 0;
};

inline constexpr int similarity_band_values = 8;

// Bytes of band sums for images of up to max_rows rows, and of histograms for `threads` threads.
std::size_t similarity_band_bytes(int max_rows);
std::size_t similarity_histogram_bytes(int threads, int bins);

// The measure's value; false (and *value untouched) when it is undefined: fewer than two pixels
// in the mask, an image constant over it (no variance, no gradient, a single histogram bin), or a
// value that is not finite. Needs ws.bins in [min_histogram_bins, max_histogram_bins] for mutual
// information. Images must be finite.
bool similarity(Measure measure, const ImagePair &images, const SimilarityWorkspace &ws, int threads, double *value);

}  // namespace drr
