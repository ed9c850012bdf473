#include "planner.hpp"

#include <cmath>
#include <cstdint>

#include "context.hpp"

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
    if (!std::isfinite(config.trilinear_step_mm)) return Status::not_finite;
    if (config.slab_buffer_bytes != 0 && (config.features & feature_lightfield) == 0) return Status::argument;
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
    if ((config.features & feature_lightfield) != 0) {
        layout.slabs = layout.total;
        layout.total += align_up(std::size_t(config.max_views) * sizeof(SlabSlot));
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
