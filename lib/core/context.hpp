#pragma once
// The state of one context, placed at the start of caller memory. It holds offsets, never
// pointers into itself, so it stays valid when the memory is copied.
#include <cstddef>
#include <cstdint>

#include "planner.hpp"
#include "status.hpp"
#include "types.hpp"
#include "volume.hpp"

namespace drr {

class Context {
public:
    // Places a context in `memory` (context_alignment aligned, `bytes` long).
    static Status init(void *memory, std::size_t bytes, const Config &config, Context **out);

    // Null-safe check that `context` points to an initialised context.
    static bool is_valid(const Context *context);

    Status set_volume(const VolumeDesc &volume, const double isocenter_ct_mm[3]);
    Status set_view(int index, const ViewDesc &view);
    Status render(int view, Method method, const Pose &pose, float *image, std::size_t image_len);

    const Config &config() const { return config_; }
    const IndexBox &tissue_box() const { return tissue_; }

private:
    static constexpr std::uint64_t magic_value = 0x4452522d43545831ull;  // "DRR-CTX1"

    ViewDesc *views() { return reinterpret_cast<ViewDesc *>(reinterpret_cast<char *>(this) + layout_.views); }
    bool view_is_set(int index) const { return (views_set_ >> index) & 1u; }

    std::uint64_t magic_ = 0;
    Config config_;
    Layout layout_;
    bool has_volume_ = false;
    VoxelGrid grid_;
    IndexBox tissue_;
    double isocenter_ct_mm_[3] = {0, 0, 0};
    double trilinear_step_mm_ = 1.0;
    std::uint64_t views_set_ = 0;
};

}  // namespace drr
