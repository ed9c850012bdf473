// SPDX-License-Identifier: Apache-2.0
// drr-context-sizes: the bytes drr_context_size() asks for typical scenes of the default geometry,
// as a Markdown table: what a controller reserves for each configuration (docs/building.md,
// "Leaving features out"). Configurations of features that this build of the library left out say so.
// The slabs are the default scene's (uint16, planned by drr_slab_plan() on the default phantom).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>

#include "drr/drr.h"
#include "timing_context.hpp"
#include "timing_options.hpp"
#include "timing_scene.hpp"

namespace drr::timing {
namespace {

constexpr uint32_t siddon = DRR_FEATURE_SIDDON, trilinear = DRR_FEATURE_TRILINEAR, lightfield = DRR_FEATURE_LIGHTFIELD,
                   registration = DRR_FEATURE_REGISTRATION;

struct TypicalScene {
    const char *name;
    uint32_t features;
    int views;
    bool slabs_loaded;   // into the context (slab_buffer_bytes), else borrowed (drr_attach_slab)
    int histogram_bins;  // mutual information; 0: NCC and gradient correlation only
    bool calibration = false;  // room for a HU-to-mu calibration curve and its table
};

constexpr TypicalScene typical_scenes[] = {
    {"one view, exact ray casting", siddon, 1, false, 0},
    {"one view, exact and trilinear ray casting", siddon | trilinear, 1, false, 0},
    {"one view, ray casting through a calibration curve", siddon | trilinear, 1, false, 0, true},
    {"one view, ray cast, registration (NCC, GC)", siddon | registration, 1, false, 0},
    {"one view, ray cast, registration with MI (32 bins)", siddon | registration, 1, false, 32},
    {"two views, ray cast, registration (NCC, GC)", siddon | registration, 2, false, 0},
    {"two views, slabs borrowed", lightfield, 2, false, 0},
    {"two views, slabs loaded into the context", lightfield, 2, true, 0},
    {"two views, slabs borrowed, registration (NCC, GC)", lightfield | registration, 2, false, 0},
    {"two views, slabs loaded, registration with MI (32 bins)", lightfield | registration, 2, true, 32},
};

std::string feature_names(uint32_t features) {
    std::string out;
    const auto add = [&](uint32_t bit, const char *name) {
        if ((features & bit) == 0) return;
        if (!out.empty()) out += " + ";
        out += name;
    };
    add(siddon, "siddon");
    add(trilinear, "trilinear");
    add(lightfield, "lightfield");
    add(registration, "registration");
    return out.empty() ? "none" : out;
}

std::string mib(std::uint64_t bytes) {
    char text[32];
    std::snprintf(text, sizeof text, "%.2f", double(bytes) / (1024.0 * 1024.0));
    return text;
}

// Bytes of each view's slab of the default scene (header and uint16 payload), 0 for a build
// without light fields.
void plan_slab_bytes(const TimingScene &scene, int threads, std::uint64_t bytes[max_views]) {
    std::fill(bytes, bytes + max_views, 0);
    if ((drr_compiled_features() & lightfield) == 0) return;
    Context planner;
    open_context(scene_config(scene, lightfield, threads), scene, planner);
    for (int k = 0; k < scene.views; ++k) {
        drr_slab_info info;
        check(drr_slab_plan(planner.ctx, k, &scene.search, scene.focal_mm, scene.image_mm, DRR_SLAB_U16, &info),
              "drr_slab_plan");
        bytes[k] = DRR_SLAB_HEADER_BYTES + info.payload_bytes;
    }
}

int run(int cols, int rows, int threads) {
    TimingScene scene;
    make_phantom(scene);
    set_default_views(scene, max_views, cols, rows);
    std::uint64_t slab_bytes[max_views];
    plan_slab_bytes(scene, threads, slab_bytes);
    const std::uint64_t largest_slab = *std::max_element(slab_bytes, slab_bytes + max_views);

    std::printf("drr-context-sizes, library %u, built with: %s\n", unsigned(drr_version_number()),
                feature_names(drr_compiled_features()).c_str());
    std::printf("scene: %s; %d threads\n", scene.description.c_str(), threads);
    if (largest_slab != 0)
        std::printf("slabs: uint16, %.4g mm / %.4g mm: %llu and %llu bytes (AP, lateral)\n", scene.focal_mm,
                    scene.image_mm, (unsigned long long)slab_bytes[0], (unsigned long long)slab_bytes[1]);
    std::printf("\n| scene | features | context bytes | MiB | slab bytes outside the context |\n");
    std::printf("| --- | --- | ---: | ---: | ---: |\n");
    for (const TypicalScene &t : typical_scenes) {
        const bool in_build = (drr_compiled_features() & t.features) == t.features;
        scene.views = t.views;
        drr_config config = scene_config(scene, t.features, threads);
        config.histogram_bins = t.histogram_bins;
        config.calibration = t.calibration ? 1 : 0;
        if (t.slabs_loaded) config.slab_buffer_bytes = largest_slab;
        std::uint64_t outside = 0;
        if ((t.features & lightfield) != 0 && !t.slabs_loaded)
            for (int k = 0; k < t.views; ++k) outside += slab_bytes[k];
        const std::size_t bytes = in_build ? drr_context_size(&config) : 0;
        if (in_build && bytes == 0) throw std::runtime_error(std::string("drr_context_size is 0 for ") + t.name);
        if (!in_build)
            std::printf("| %s | %s | not in this build | | |\n", t.name, feature_names(t.features).c_str());
        else
            std::printf("| %s | %s | %zu | %s | %s |\n", t.name, feature_names(t.features).c_str(), bytes,
                        mib(bytes).c_str(), outside != 0 ? std::to_string(outside).c_str() : "0");
    }
    return 0;
}

void usage(std::FILE *to) {
    std::fprintf(to,
                 "usage: drr-context-sizes [--cols N] [--rows N] [--threads N]\n"
                 "Prints drr_context_size() for typical scenes of the default geometry (AP and lateral\n"
                 "views, the default phantom and search space) as a Markdown table.\n"
                 "  --cols N, --rows N  detector pixels, %d..%d, over the 400 mm field (512 x 512)\n"
                 "  --threads N         1..%d (2); the mutual-information histograms grow with it\n",
                 DRR_MIN_LEVEL_PIXELS, DRR_MAX_DETECTOR_PIXELS, DRR_MAX_THREADS);
}

}  // namespace
}  // namespace drr::timing

int main(int argc, char **argv) {
    using namespace drr::timing;
    int cols = 512, rows = 512, threads = 2;
    for (int i = 1; i < argc; i += 2) {  // options and their values, in pairs
        const std::string name = argv[i];
        if (name == "--help" || name == "-h") {
            usage(stdout);
            return 0;
        }
        const char *value = i + 1 < argc ? argv[i + 1] : nullptr;
        bool ok = false;
        if (name == "--cols") ok = parse_int(value, DRR_MIN_LEVEL_PIXELS, DRR_MAX_DETECTOR_PIXELS, cols);
        if (name == "--rows") ok = parse_int(value, DRR_MIN_LEVEL_PIXELS, DRR_MAX_DETECTOR_PIXELS, rows);
        if (name == "--threads") ok = parse_int(value, 1, DRR_MAX_THREADS, threads);
        if (!ok) {
            std::fprintf(stderr, "drr-context-sizes: bad option or value at '%s'\n", name.c_str());
            usage(stderr);
            return 2;
        }
    }
    try {
        return run(cols, rows, threads);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "drr-context-sizes: %s\n", e.what());
        return 1;
    }
}
