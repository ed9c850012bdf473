// SPDX-License-Identifier: Apache-2.0
#include "common/slab_build.hpp"

#include "common/slab_fit.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

namespace drr::tools {
namespace {

drr_config builder_config(const Scene &scene, int threads) {
    Scene building = scene;
    building.threads = threads;
    building.features = DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD;
    building.slab.loaded = false;
    return scene_config(building, 0);
}

}  // namespace

SlabBuilder::SlabBuilder(const Scene &s, int threads)
    : scene(s), ct(load_scene_ct(s)), isocenter(scene_isocenter(s, ct)), session(builder_config(s, threads)) {
    session.set_volume(ct.volume, isocenter.data());
    for (std::size_t k = 0; k < scene.views.size(); ++k) session.set_view(int(k), scene.views[k]);
}

drr_slab_info SlabBuilder::plan(int view) const { return plan(view, scene.slab.focal_mm, scene.slab.image_mm); }

drr_slab_info SlabBuilder::plan(int view, double focal_mm, double image_mm) const {
    drr_slab_info info;
    check(drr_slab_plan(session.context(), view, &scene.search, focal_mm, image_mm, scene.slab.value_type, &info),
          "drr_slab_plan (view " + std::to_string(view) + ")");
    return info;
}

std::vector<float> build_slices(SlabBuilder &builder, const drr_slab_info &info, std::uint64_t first, std::uint64_t end,
                                Progress *progress) {
    const std::size_t per_slice = std::size_t(info.s.count) * std::size_t(info.t.count);
    std::vector<float> samples(std::size_t(end - first) * per_slice);
    const int r = builder.scene.slab.fit_supersample;
    const bool fit = r >= 2;
    const drr_slab_info fine = fit ? fine_slice_info(info, r) : info;
    std::vector<float> fine_slice(fit ? std::size_t(fine.s.count) * std::size_t(fine.t.count) : 0);
    for (std::uint64_t slice = first; slice < end; ++slice) {
        const int32_t iu = int32_t(slice / std::uint64_t(info.v.count));
        const int32_t iv = int32_t(slice % std::uint64_t(info.v.count));
        float *out = samples.data() + std::size_t(slice - first) * per_slice;
        if (fit) {
            check(drr_slab_render_slice(builder.session.context(), &fine, iu, iv, fine_slice.data(), fine_slice.size()),
                  "drr_slab_render_slice (fine)");
            fit_slice(info, r, fine_slice.data(), out);
        } else {
            check(drr_slab_render_slice(builder.session.context(), &info, iu, iv, out, per_slice),
                  "drr_slab_render_slice");
        }
        if (progress != nullptr) progress->advance(1);
    }
    return samples;
}

std::vector<unsigned char> encode_payload(const std::vector<float> &samples, drr_slab_info *info) {
    info->scale = 1.0;
    if (info->value_type == DRR_SLAB_U16) {
        const float largest = samples.empty() ? 0.0f : *std::max_element(samples.begin(), samples.end());
        if (largest > 0.0f) info->scale = double(largest) / 65535.0;
    }
    const std::size_t bytes_per_value = info->value_type == DRR_SLAB_F32 ? 4 : 2;
    std::vector<unsigned char> payload(samples.size() * bytes_per_value);
    check(drr_slab_encode_values(samples.data(), samples.size(), info->value_type, info->scale, payload.data()),
          "drr_slab_encode_values");
    info->payload_bytes = payload.size();
    return payload;
}

std::vector<SlabBlob> build_scene_slabs(SlabBuilder &builder) {
    std::vector<SlabBlob> slabs;
    for (int v = 0; v < int(builder.scene.views.size()); ++v) {
        drr_slab_info info = builder.plan(v);
        const std::uint64_t slices = std::uint64_t(info.u.count) * std::uint64_t(info.v.count);
        Progress progress("slab of view " + std::to_string(v), slices, "slices");
        const std::vector<float> samples = build_slices(builder, info, 0, slices, &progress);
        progress.finish();
        const std::vector<unsigned char> payload = encode_payload(samples, &info);
        slabs.push_back(make_slab_blob(info, payload.data()));
    }
    return slabs;
}

std::uint64_t parse_bytes(const std::string &text) {
    std::size_t used = 0;
    double value = 0.0;
    try {
        value = std::stod(text, &used);
    } catch (const std::exception &) {
        throw std::invalid_argument("'" + text + "' is not a size in bytes");
    }
    std::string suffix = text.substr(used);
    for (char &c : suffix) c = char(std::toupper(static_cast<unsigned char>(c)));
    if (suffix.size() == 3 && suffix.substr(1) == "IB") suffix = suffix.substr(0, 1);
    double unit = 1.0;
    if (suffix == "K")
        unit = 1024.0;
    else if (suffix == "M")
        unit = 1048576.0;
    else if (suffix == "G")
        unit = 1073741824.0;
    else if (suffix == "T")
        unit = 1099511627776.0;
    else if (!suffix.empty() && suffix != "B")
        throw std::invalid_argument("'" + text + "': unknown size suffix");
    if (!std::isfinite(value) || value < 0.0) throw std::invalid_argument("'" + text + "' is not a size in bytes");
    return std::uint64_t(value * unit);
}

}  // namespace drr::tools
