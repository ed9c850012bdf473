// SPDX-License-Identifier: Apache-2.0
#include "timing_slab.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "timing_context.hpp"

namespace drr::timing {
namespace {

// Floats the in-memory build may hold: beyond this, build the slab on the host and pass --slab.
constexpr std::uint64_t max_built_samples = std::uint64_t(1) << 28;

struct CloseFile {
    void operator()(std::FILE *f) const { std::fclose(f); }
};

void read_slab(const std::string &path, AlignedArray<unsigned char> &blob, drr_slab_info &info) {
    std::unique_ptr<std::FILE, CloseFile> file(std::fopen(path.c_str(), "rb"));
    if (!file) throw std::runtime_error(path + ": cannot open the slab file");
    unsigned char header[DRR_SLAB_HEADER_BYTES];
    const std::size_t got = std::fread(header, 1, sizeof header, file.get());
    check(drr_slab_read_header(header, got, &info), path + ": drr_slab_read_header");
    const std::uint64_t total = DRR_SLAB_HEADER_BYTES + info.payload_bytes;
    if (total > SIZE_MAX) throw std::runtime_error(path + ": the slab does not fit in this machine's memory");
    blob = AlignedArray<unsigned char>(std::size_t(total));
    std::copy(header, header + DRR_SLAB_HEADER_BYTES, blob.data());
    const std::size_t payload = std::size_t(info.payload_bytes);
    if (std::fread(blob.data() + DRR_SLAB_HEADER_BYTES, 1, payload, file.get()) != payload)
        throw std::runtime_error(path + ": shorter than its header says");
    if (std::fgetc(file.get()) != EOF) throw std::runtime_error(path + ": longer than its header says");
}

}  // namespace

std::uint64_t Slabs::bytes() const {
    std::uint64_t sum = 0;
    for (int k = 0; k < count; ++k) sum += blob[k].size();
    return sum;
}

void build_slabs(const TimingScene &scene, int threads, Slabs &out) {
    Context builder;
    open_context(scene_config(scene, DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD, threads), scene, builder);
    out.count = scene.views;
    for (int k = 0; k < scene.views; ++k) {
        drr_slab_info &info = out.info[k];
        check(drr_slab_plan(builder.ctx, k, &scene.search, scene.focal_mm, scene.image_mm, DRR_SLAB_U16, &info),
              "drr_slab_plan");
        const std::uint64_t per_slice = std::uint64_t(info.s.count) * std::uint64_t(info.t.count);
        const std::uint64_t slices = std::uint64_t(info.u.count) * std::uint64_t(info.v.count);
        if (per_slice * slices > max_built_samples || DRR_SLAB_HEADER_BYTES + info.payload_bytes > SIZE_MAX)
            throw std::runtime_error("the slab is too large to build in memory: use fewer pixels, or --slab");
        AlignedArray<float> samples(std::size_t(per_slice * slices));
        float largest = 0.0f;
        for (std::uint64_t i = 0; i < slices; ++i) {
            float *slice = samples.data() + i * per_slice;
            check(drr_slab_render_slice(builder.ctx, &info, int32_t(i / std::uint64_t(info.v.count)),
                                        int32_t(i % std::uint64_t(info.v.count)), slice, std::size_t(per_slice)),
                  "drr_slab_render_slice");
            largest = std::max(largest, *std::max_element(slice, slice + per_slice));
        }
        info.scale = largest > 0.0f ? double(largest) / 65535.0 : 1.0;
        out.blob[k] = AlignedArray<unsigned char>(std::size_t(DRR_SLAB_HEADER_BYTES + info.payload_bytes));
        unsigned char *payload = out.blob[k].data() + DRR_SLAB_HEADER_BYTES;
        check(drr_slab_encode_values(samples.data(), samples.size(), DRR_SLAB_U16, info.scale, payload),
              "drr_slab_encode_values");
        check(drr_slab_checksum(payload, std::size_t(info.payload_bytes), &info.payload_checksum), "drr_slab_checksum");
        check(drr_slab_write_header(&info, out.blob[k].data(), DRR_SLAB_HEADER_BYTES), "drr_slab_write_header");
    }
    char text[160];
    std::snprintf(text, sizeof text, "built in memory: %d x %d focal x %d x %d image samples (%.4g / %.4g mm), u16",
                  int(out.info[0].u.count), int(out.info[0].v.count), int(out.info[0].s.count),
                  int(out.info[0].t.count), scene.focal_mm, scene.image_mm);
    out.description = text;
}

void read_slabs(const std::vector<std::string> &paths, Slabs &out) {
    if (paths.size() > std::size_t(max_views)) throw std::runtime_error("at most 2 slab files");
    out.count = int(paths.size());
    out.description = "read from";
    for (std::size_t k = 0; k < paths.size(); ++k) {
        read_slab(paths[k], out.blob[k], out.info[k]);
        out.description += " " + paths[k];
    }
}

void set_slab_views(const Slabs &slabs, TimingScene &scene) {
    scene.views = slabs.count;
    scene.search = slabs.info[0].search;
    for (int k = 0; k < slabs.count; ++k) {
        scene.view[k] = slabs.info[k].view;
        for (int p = 0; p < 6; ++p) {
            scene.search.lo[p] = std::max(scene.search.lo[p], slabs.info[k].search.lo[p]);
            scene.search.hi[p] = std::min(scene.search.hi[p], slabs.info[k].search.hi[p]);
        }
    }
    for (int p = 0; p < 6; ++p)
        if (scene.search.lo[p] > scene.search.hi[p])
            throw std::runtime_error("the slabs' search spaces do not overlap");
    char text[160];
    std::snprintf(text, sizeof text, "%d view(s) from the slab headers, view 0: %d x %d pixels of %.5g mm", slabs.count,
                  int(scene.view[0].cols), int(scene.view[0].rows), scene.view[0].pixel_mm[0]);
    scene.description = text;
}

void attach_slabs(drr_context *ctx, const Slabs &slabs) {
    for (int k = 0; k < slabs.count; ++k)
        check(drr_attach_slab(ctx, k, slabs.blob[k].data(), slabs.blob[k].size()),
              "drr_attach_slab (view " + std::to_string(k) + ")");
}

}  // namespace drr::timing
