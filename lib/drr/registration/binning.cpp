// SPDX-License-Identifier: Apache-2.0
#include "drr/registration/binning.hpp"

#include <cstddef>

namespace drr {

ViewDesc binned_imager(const ViewDesc &view) {
    ViewDesc binned = view;
    binned.cols = view.cols / 2;
    binned.rows = view.rows / 2;
    // Fine pixel a sits at (a - (cols - 1) / 2) * pitch from the centre; binned pixel c averages
    // a = 2c and 2c + 1, which puts the binned centre (2 * binned cols - cols) / 2 pitches away.
    const double shift_u = 0.5 * double(2 * binned.cols - view.cols) * view.pixel_mm[0];
    const double shift_v = 0.5 * double(2 * binned.rows - view.rows) * view.pixel_mm[1];
    for (int i = 0; i < 3; ++i)
        binned.detector_center_mm[i] += shift_u * view.detector_u[i] + shift_v * view.detector_v[i];
    binned.pixel_mm[0] = 2.0 * view.pixel_mm[0];
    binned.pixel_mm[1] = 2.0 * view.pixel_mm[1];
    return binned;
}

void bin_image(const float *image, const std::uint8_t *mask, int cols, int rows, float *out, std::uint8_t *out_mask) {
    const int binned_cols = cols / 2, binned_rows = rows / 2;
    for (int b = 0; b < binned_rows; ++b)
        for (int a = 0; a < binned_cols; ++a) {
            const std::size_t top = std::size_t(2 * b) * std::size_t(cols) + std::size_t(2 * a);
            const std::size_t bottom = top + std::size_t(cols);
            const std::size_t at = std::size_t(b) * std::size_t(binned_cols) + std::size_t(a);
            // Quartered first: four finite floats near the largest would overflow as a sum.
            out[at] =
                (0.25f * image[top] + 0.25f * image[top + 1]) + (0.25f * image[bottom] + 0.25f * image[bottom + 1]);
            if (mask != nullptr)
                out_mask[at] = (mask[top] != 0 && mask[top + 1] != 0 && mask[bottom] != 0 && mask[bottom + 1] != 0);
        }
}

}  // namespace drr
