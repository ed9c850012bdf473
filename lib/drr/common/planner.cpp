// SPDX-License-Identifier: Apache-2.0
#include "drr/common/planner.hpp"

#include <cmath>
#include <cstdint>

#include "drr/common/calibration.hpp"
#include "drr/common/context.hpp"
#include "drr/common/features.hpp"
#include "drr/common/view_output.hpp"
#include "drr/registration/similarity.hpp"

namespace drr {
namespace {

constexpr std::size_t align_up(std::size_t bytes) {
    return (bytes + context_alignment - 1) / context_alignment * context_alignment;
}

}  // namespace

Status check_config(const Config &config) {
    if (config.threads < 1 || config.threads > max_threads) return Status::argument;
    if (config.max_views < 1 || config.max_views > max_views) return Status::argument;
    if (config.max_cols < 1 || config.max_cols > max_detector_pixels) return Status::argument;
    if (config.max_rows < 1 || config.max_rows > max_detector_pixels) return Status::argument;
    if (config.features == 0 || (config.features & ~known_features) != 0) return Status::argument;
    if ((config.features & ~compiled_features) != 0) return Status::unsupported;
    if (!std::isfinite(config.trilinear_step_mm)) return Status::not_finite;
    if (config.slab_buffer_bytes != 0 && (config.features & feature_lightfield) == 0) return Status::argument;
    if (config.histogram_bins != 0 &&
        ((config.features & feature_registration) == 0 || config.histogram_bins < min_histogram_bins ||
         config.histogram_bins > max_histogram_bins))
        return Status::argument;
    // Registration renders its DRRs with a method of the configuration.
    if ((config.features & feature_registration) != 0 && (config.features & ~feature_registration) == 0)
        return Status::argument;
    if (config.trilinear_step_mm != 0.0 &&
        !(config.trilinear_step_mm >= min_spacing_mm && config.trilinear_step_mm <= max_coordinate_mm))
        return Status::argument;
    return Status::ok;
}

Status plan_layout(const Config &config, Layout *out) {
    const Status status = check_config(config);
    if (status != Status::ok) return status;
    Layout layout;
    layout.views = align_up(sizeof(Context));
    layout.total = layout.views + align_up(std::size_t(config.max_views) * sizeof(ViewDesc));
    layout.outputs = layout.total;
    layout.total += align_up(std::size_t(config.max_views) * sizeof(ViewOutput));
    if ((config.features & feature_lightfield) != 0) {
        layout.slabs = layout.total;
        layout.total += align_up(std::size_t(config.max_views) * sizeof(SlabSlot));
    }
    // Registration's buffers; their sizes come from similarity.cpp and binning.cpp, which a build
    // without registration leaves out (its configurations are refused above).
    if constexpr (with_registration) {
        if ((config.features & feature_registration) != 0) {
            // One DRR, the binned radiographs and masks, and two derivative images of every level per
            // view: just over 4 planes of floats (up to 4 x 64 x 16384^2, beyond a 32-bit address space).
            const double image_bytes =
                4.5 * double(config.max_views) * config.max_cols * config.max_rows * sizeof(float);
            if (!(image_bytes < double(SIZE_MAX / 4))) return Status::argument;
            layout.drr_images = layout.total;
            layout.total += align_up(std::size_t(config.max_views) * std::size_t(config.max_cols) *
                                     std::size_t(config.max_rows) * sizeof(float));
            // Each radiograph binned for coarse-to-fine (its coarse levels: under a third of a plane),
            // with the mask binned alike.
            const std::size_t coarse = coarse_pixels(config.max_cols, config.max_rows);
            layout.coarse_radiographs = layout.total;
            layout.total += align_up(std::size_t(config.max_views) * coarse * sizeof(float));
            layout.coarse_masks = layout.total;
            layout.total += align_up(std::size_t(config.max_views) * coarse);
            // Sobel derivatives of each radiograph, at every level, for gradient correlation.
            layout.radiograph_gradients = layout.total;
            layout.total +=
                align_up(std::size_t(config.max_views) * 2 *
                         (std::size_t(config.max_cols) * std::size_t(config.max_rows) + coarse) * sizeof(float));
            layout.band_sums = layout.total;
            layout.total += align_up(similarity_band_bytes(config.max_rows));
            if (config.histogram_bins != 0) {
                layout.histograms = layout.total;
                layout.total += align_up(similarity_histogram_bytes(config.threads, config.histogram_bins));
            }
        }
    }
    if (config.calibration) {
        layout.calibration_table = layout.total;
        layout.total += align_up(calibration_table_entries * sizeof(float));
    }
    if (config.slab_buffer_bytes != 0) {
        // The buffers must fit the address space with the rest (a 32-bit controller).
        const std::uint64_t room = std::uint64_t(SIZE_MAX - layout.total) / std::uint64_t(config.max_views);
        if (room < context_alignment || config.slab_buffer_bytes > room - context_alignment) return Status::argument;
        layout.slab_buffers = layout.total;
        layout.slab_buffer_stride = align_up(std::size_t(config.slab_buffer_bytes));
        layout.total += std::size_t(config.max_views) * layout.slab_buffer_stride;
    }
    *out = layout;
    return Status::ok;
}

}  // namespace drr
