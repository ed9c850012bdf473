// SPDX-License-Identifier: Apache-2.0
#include "timing_context.hpp"

#include <cstring>
#include <stdexcept>

namespace drr::timing {

void check(drr_status status, const std::string &call) {
    if (status != DRR_OK) throw std::runtime_error(call + " failed: " + drr_status_string(status));
}

drr_config scene_config(const TimingScene &scene, uint32_t features, int threads) {
    drr_config config;
    std::memset(&config, 0, sizeof config);
    config.struct_size = sizeof config;
    config.threads = threads;
    config.max_views = scene.views;
    config.max_cols = scene_max_cols(scene);
    config.max_rows = scene_max_rows(scene);
    config.features = features;
    return config;
}

void open_context(const drr_config &config, const TimingScene &scene, Context &out) {
    out.bytes = drr_context_size(&config);
    if (out.bytes == 0) {
        // An invalid configuration: init without memory says why.
        drr_context *unused = nullptr;
        const drr_status why = drr_context_init(nullptr, 0, &config, &unused);
        check(why != DRR_OK ? why : DRR_ERR_ARGUMENT, "drr_context_size");
    }
    out.memory = AlignedArray<unsigned char>(out.bytes);
    check(drr_context_init(out.memory.data(), out.bytes, &config, &out.ctx), "drr_context_init");
    check(drr_set_volume(out.ctx, &scene.volume, scene.isocenter_ct_mm), "drr_set_volume");
    for (int k = 0; k < scene.views; ++k)
        check(drr_set_view(out.ctx, k, &scene.view[k]), "drr_set_view (view " + std::to_string(k) + ")");
}

}  // namespace drr::timing
