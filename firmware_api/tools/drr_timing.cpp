// SPDX-License-Identifier: Apache-2.0
// drr-timing: the target's timing program. Renders and registers the default scene many times in
// fixed memory and reports each call's latency: min, median, p99, p99.9, max and jitter.
// Firmware dependencies only (drr.h, the default phantom, the C++ standard library, OpenMP, POSIX):
// it needs no file. docs/tools.md, "Timing on the target (drr-timing)".
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <stdexcept>
#include <string>

#include "aligned_array.hpp"
#include "machine.hpp"
#include "drr/drr.h"
#include "timing_context.hpp"
#include "timing_options.hpp"
#include "timing_pin.hpp"
#include "timing_registration.hpp"
#include "timing_scene.hpp"
#include "timing_slab.hpp"
#include "timing_stats.hpp"

namespace drr::timing {
namespace {

// Everything a run holds, allocated once by prepare() before the first timed call.
struct Run {
    TimingOptions options;
    int cpus = 1, threads = 1;
    TimingScene scene;
    Slabs slabs;
    Context context;
    std::size_t pixels = 0;           // of the largest view: each view's image and radiograph
    AlignedArray<float> images;       // views * pixels: the renders' output
    AlignedArray<float> radiographs;  // views * pixels: the DRRs at the truth pose
    const float *radiograph[max_views] = {nullptr, nullptr};
    drr_pose truth{};
    drr_register_params params{};
    AlignedArray<drr_pose> poses, starts;  // per render, per registration
    AlignedArray<drr_register_result> results;
    AlignedArray<std::int64_t> render_ns, register_ns, sorted;
    std::string pinning;  // what pin_threads() said
    std::string load;     // /proc/loadavg before the run: how busy the machine was
};

std::string load_average() {
    char text[64] = "unknown";
    if (std::FILE *f = std::fopen("/proc/loadavg", "r")) {
        float one = 0, five = 0, fifteen = 0;
        if (std::fscanf(f, "%f %f %f", &one, &five, &fifteen) == 3)
            std::snprintf(text, sizeof text, "%.2f %.2f %.2f (1, 5, 15 min)", one, five, fifteen);
        std::fclose(f);
    }
    return text;
}

// Render call i's pose: spread over the middle half of the search space, the same in every run.
drr_pose render_pose(const drr_search_space &s, int i) {
    double p[6];
    for (int k = 0; k < 6; ++k)
        p[k] = 0.5 * (s.lo[k] + s.hi[k]) + 0.25 * (s.hi[k] - s.lo[k]) * std::sin(1.7 * i + 0.9 * k);
    return {p[0], p[1], p[2], p[3], p[4], p[5]};
}

void prepare(Run &run) {
    const TimingOptions &o = run.options;
    const int32_t method = o.method;
    run.load = load_average();
    run.cpus = usable_cpus();  // before pinning narrows this thread's mask
    run.threads = o.threads > 0 ? o.threads : std::min(run.cpus, DRR_MAX_THREADS);
    if (!o.slabs.empty()) {  // first: a bad file fails before the phantom is built
        read_slabs(o.slabs, run.slabs);
        set_slab_views(run.slabs, run.scene);
    }
    std::fprintf(stderr, "drr-timing: building the default phantom...\n");
    make_phantom(run.scene);
    if (o.slabs.empty()) {
        set_default_views(run.scene, o.views, o.cols, o.rows);
        if (method == DRR_METHOD_LIGHTFIELD) {
            std::fprintf(stderr, "drr-timing: building the slab in memory...\n");
            build_slabs(run.scene, run.threads, run.slabs);
        }
    }
    const TimingScene &scene = run.scene;
    const uint32_t features = feature_of(method) | (o.registrations > 0 ? DRR_FEATURE_REGISTRATION : 0u);
    open_context(scene_config(scene, features, run.threads), scene, run.context);
    if (method == DRR_METHOD_LIGHTFIELD) attach_slabs(run.context.ctx, run.slabs);

    const std::size_t views = std::size_t(scene.views);
    const std::size_t renders = std::size_t(o.renders), registrations = std::size_t(o.registrations);
    run.pixels = std::size_t(scene_max_cols(scene)) * std::size_t(scene_max_rows(scene));
    run.images = AlignedArray<float>(views * run.pixels);
    run.radiographs = AlignedArray<float>(registrations > 0 ? views * run.pixels : 0);
    run.poses = AlignedArray<drr_pose>(renders);
    run.starts = AlignedArray<drr_pose>(registrations);
    run.results = AlignedArray<drr_register_result>(registrations);
    run.render_ns = AlignedArray<std::int64_t>(renders);
    run.register_ns = AlignedArray<std::int64_t>(registrations);
    run.sorted = AlignedArray<std::int64_t>(std::max(renders, registrations));
    std::fill(run.images.data(), run.images.data() + run.images.size(), 0.0f);
    for (std::size_t i = 0; i < renders; ++i) run.poses[i] = render_pose(scene.search, int(i));
    for (std::size_t r = 0; r < registrations; ++r) run.starts[r] = start_pose(scene.search, int(r));
    run.truth = truth_pose(scene.search);
    run.params = register_params(scene, method);
    for (std::size_t v = 0; v < views && registrations > 0; ++v) {
        float *image = run.radiographs.data() + v * run.pixels;
        check(drr_render(run.context.ctx, int32_t(v), method, &run.truth, image, run.pixels),
              "drr_render (radiograph at the truth pose)");
        run.radiograph[v] = image;
    }
    if (o.pin) run.pinning = pin_threads(run.threads);
    for (std::size_t v = 0; v < views; ++v)  // warm-up, untimed
        check(drr_render(run.context.ctx, int32_t(v), method, &run.poses[0], run.images.data() + v * run.pixels,
                         run.pixels),
              "drr_render (warm-up)");
}

// The timed calls: no allocation, no I/O, no output.
void time_calls(Run &run) {
    drr_context *ctx = run.context.ctx;
    const int32_t method = run.options.method;
    const int views = run.scene.views;
    drr_status render_status = DRR_OK, register_status = DRR_OK;
    for (std::size_t i = 0; i < run.poses.size(); ++i) {
        const int v = int(i % std::size_t(views));
        float *image = run.images.data() + std::size_t(v) * run.pixels;
        const std::int64_t t0 = now_ns();
        const drr_status s = drr_render(ctx, v, method, &run.poses[i], image, run.pixels);
        run.render_ns[i] = now_ns() - t0;
        if (render_status == DRR_OK) render_status = s;
    }
    for (std::size_t r = 0; r < run.starts.size(); ++r) {
        const std::int64_t t0 = now_ns();
        const drr_status s = drr_register(ctx, run.radiograph, &run.params, &run.starts[r], &run.results[r]);
        run.register_ns[r] = now_ns() - t0;
        if (register_status == DRR_OK) register_status = s;
    }
    check(render_status, "drr_render (timed)");
    check(register_status, "drr_register (timed)");
}

void print_setup(const Run &run) {
    char date[32] = "unknown";
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    if (gmtime_r(&now, &utc) != nullptr) std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", &utc);
    const char *wait_policy = std::getenv("OMP_WAIT_POLICY");
    const TimingScene &scene = run.scene;
    const int32_t method = run.options.method;
    std::printf("drr-timing, library %u\n", drr_version_number());
    std::printf("machine: %s, %d usable CPUs\n", drr::bench::describe_machine().c_str(), run.cpus);
    std::printf("date: %s\n", date);
    std::printf("load average before the run: %s\n", run.load.c_str());
    std::printf("scene: default torso phantom %dx%dx%d at %g mm; %s\n", scene.volume.dims[0], scene.volume.dims[1],
                scene.volume.dims[2], scene.volume.spacing_mm[0], scene.description.c_str());
    std::printf("method: %s, %d view(s)\n", method_name(method), scene.views);
    std::printf("threads: %d (OMP_WAIT_POLICY %s)\n", run.threads, wait_policy != nullptr ? wait_policy : "unset");
    if (!run.options.pin)
        std::printf("pinning: off\n");
    else if (run.pinning.empty())
        std::printf("pinning: thread i on usable CPU i (mod %d), checked\n", run.cpus);
    else
        std::printf("pinning: failed: %s\n", run.pinning.c_str());
    std::printf("context bytes: %zu\n", run.context.bytes);
    if (method == DRR_METHOD_LIGHTFIELD)
        std::printf("slab bytes: %llu (%d view(s), %s)\n", static_cast<unsigned long long>(run.slabs.bytes()),
                    run.slabs.count, run.slabs.description.c_str());
    else
        std::printf("slab bytes: 0\n");
    std::printf(
        "timed: %zu renders (views in turn, poses over the middle half of the search space, after one "
        "untimed per view), %zu registrations\n",
        run.poses.size(), run.starts.size());
}

void write_csv(const Run &run, const std::string &render_call, const std::string &register_call) {
    const std::string &path = run.options.csv;
    std::FILE *f = std::fopen(path.c_str(), "w");
    if (f == nullptr) throw std::runtime_error(path + ": cannot write the CSV file");
    std::fprintf(f, "call,index,view,ms\n");
    for (std::size_t i = 0; i < run.render_ns.size(); ++i)
        std::fprintf(f, "%s,%zu,%zu,%.6f\n", render_call.c_str(), i, i % std::size_t(run.scene.views),
                     double(run.render_ns[i]) * 1e-6);
    for (std::size_t r = 0; r < run.register_ns.size(); ++r)
        std::fprintf(f, "%s,%zu,all,%.6f\n", register_call.c_str(), r, double(run.register_ns[r]) * 1e-6);
    if (std::fclose(f) != 0) throw std::runtime_error(path + ": cannot write the CSV file");
}

void report(Run &run) {
    print_setup(run);
    std::printf("latency in ms, nearest-rank percentiles; jitter = p99.9 - median, spread = max - min\n");
    print_latency_header(stdout);
    const std::string render_call = std::string("render ") + method_name(run.options.method);
    const std::string register_call = std::string("register ") + method_name(run.options.method);
    print_latency_row(stdout, render_call.c_str(),
                      summarize(run.render_ns.data(), run.render_ns.size(), run.sorted.data()));
    if (run.register_ns.size() > 0) {
        print_latency_row(stdout, register_call.c_str(),
                          summarize(run.register_ns.data(), run.register_ns.size(), run.sorted.data()));
        print_registration_line(
            stdout, summarize_registrations(run.results.data(), run.results.size(), run.truth, run.sorted.data()));
    } else {
        std::printf("registration: skipped\n");
    }
    if (!run.options.csv.empty()) write_csv(run, render_call, register_call);
}

}  // namespace
}  // namespace drr::timing

int main(int argc, char **argv) {
    using namespace drr::timing;
    Run run;
    std::string error;
    switch (parse_options(argc, argv, run.options, error)) {
        case ParseOutcome::help: print_usage(stdout); return 0;
        case ParseOutcome::usage_error:
            std::fprintf(stderr, "drr-timing: %s\n", error.c_str());
            print_usage(stderr);
            return 2;
        case ParseOutcome::run: break;
    }
    try {
        prepare(run);
        time_calls(run);
        report(run);
        return 0;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "drr-timing: %s\n", e.what());
        return 1;
    }
}
