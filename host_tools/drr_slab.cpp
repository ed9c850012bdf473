// SPDX-License-Identifier: Apache-2.0
// drr-slab: builds the light slab of every view of a scene (offline, on the host), prints a
// slab file's header, or merges the shards of a build spread over several machines.
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <thread>

#include <CLI/CLI.hpp>

#include "common/parse.hpp"
#include "common/progress.hpp"
#include "common/scene.hpp"
#include "common/session.hpp"
#include "common/slab_accuracy.hpp"
#include "common/slab_build.hpp"
#include "common/slab_file.hpp"
#include "common/slab_planner.hpp"
#include "common/tool_main.hpp"

namespace {

using namespace drr::tools;

struct Options {
    std::string scene;
    std::string out;  // pattern with {view}; default: the scene's slab.file
    int threads = 0;  // 0: the scene's
    std::string max_bytes;
    std::string shard;  // "K/N"
    bool plan_only = false;
    std::string info;
    std::string measure;  // a slab file to measure and record in place
    int check_poses = 40;
    unsigned seed = 1;
    bool merge = false;
    std::vector<std::string> shard_files;
};

std::pair<int, int> parse_shard(const std::string &text) {
    int k = -1, n = 0;
    char tail = 0;
    if (std::sscanf(text.c_str(), "%d/%d%c", &k, &n, &tail) != 2 || n < 1 || k < 0 || k >= n)
        throw std::invalid_argument("--shard must be K/N with 0 <= K < N, not '" + text + "'");
    return {k, n};
}

double mib(std::uint64_t bytes) { return double(bytes) / 1048576.0; }

// What the controller's configuration holds, before anything is built.
void print_plan(const SlabBuilder &builder, const std::vector<drr_slab_info> &plans) {
    std::uint64_t largest = 0;
    for (std::size_t k = 0; k < plans.size(); ++k) {
        const drr_slab_info &p = plans[k];
        const std::uint64_t file = p.payload_bytes + DRR_SLAB_HEADER_BYTES;
        largest = std::max(largest, file);
        std::printf("view %zu: slab %d x %d focal x %d x %d image samples (%.2f / %.2f mm), %s: %" PRIu64
                    " bytes (%.1f MiB)\n",
                    k, p.u.count, p.v.count, p.s.count, p.t.count, p.focal_mm, p.image_mm,
                    slab_value_type_name(p.value_type), file, mib(file));
    }
    Scene borrowed = builder.scene, loaded = builder.scene;
    borrowed.slab.loaded = false;
    loaded.slab.loaded = true;
    const drr_config with_borrowed = scene_config(borrowed, 0), with_loaded = scene_config(loaded, largest);
    std::printf("controller context: %zu bytes with borrowed slabs, %zu bytes (%.1f MiB) with slabs loaded into it\n",
                drr_context_size(&with_borrowed), drr_context_size(&with_loaded), mib(drr_context_size(&with_loaded)));
}

std::string shard_path(const std::string &path, int k, int n) {
    return path + ".shard" + std::to_string(k) + "of" + std::to_string(n);
}

// Below this median PSNR the light field's error is no longer small beside the radiograph's own
// (the 2005 attenuation-field study reported 43 dB on patient CTs): say so, and where it lies.
constexpr double low_psnr_db = 45.0;

// Measures the slab attached to `view` of the builder's context, and detaches it.
drr_slab_accuracy measure_attached(SlabBuilder &builder, int view, const Options &o) {
    const std::vector<drr_pose> poses = accuracy_poses(builder.scene.search, o.check_poses, o.seed);
    drr_slab_accuracy accuracy = measure_slab_accuracy(builder.session, view, poses, o.seed);
    check(drr_detach_slab(builder.session.context(), view), "drr_detach_slab");
    accuracy.fit_supersample = builder.scene.slab.fit_supersample >= 2 ? builder.scene.slab.fit_supersample : 0;
    return accuracy;
}

drr_slab_accuracy measure(SlabBuilder &builder, int view, const SlabBlob &blob, const Options &o) {
    check(drr_attach_slab(builder.session.context(), view, blob.data(), blob.size()), "drr_attach_slab");
    return measure_attached(builder, view, o);
}

void print_accuracy(int view, const drr_slab_accuracy &a) {
    std::printf("view %d measured on the scene's CT:\n%s", view, describe_accuracy(a).c_str());
    if (a.psnr_median_db < low_psnr_db) {
        const double shares[3] = {a.top_bone_edge, a.top_skin_edge, a.top_elsewhere};
        const char *names[3] = {"on steep steps inside the body (bone, or dense faces seen edge-on)",
                                "on the body's outline", "away from edges"};
        const int most = int(std::max_element(shares, shares + 3) - shares);
        std::printf("note: view %d's median PSNR %.1f dB is below %.0f dB; most of its largest errors lie %s. A finer "
                    "image-plane spacing (slab.image_mm) lowers them; slab.target_psnr_db lets the planner choose.\n",
                    view, a.psnr_median_db, low_psnr_db, names[most]);
    }
}

// Without --max-bytes, a target is met within this many bytes per view (the controller's usual
// budget; docs/benchmarks.md).
constexpr std::uint64_t default_target_bytes = std::uint64_t(512) << 20;

std::string target_text(const SlabTarget &t) {
    std::string text;
    if (t.psnr_db > 0.0) text += format("median PSNR >= %.1f dB", t.psnr_db);
    if (t.worst_psnr_db > 0.0) text += (text.empty() ? "" : " and ") + format("worst PSNR >= %.1f dB", t.worst_psnr_db);
    if (t.max_error > 0.0) text += (text.empty() ? "" : " and ") + format("largest error <= %.3g", t.max_error);
    return text;
}

std::string trial_text(const SamplingTrial &t) {
    std::string text = format("focal %g / image %g mm, %.1f MiB", t.focal_mm, t.image_mm, mib(t.file_bytes));
    if (!t.measured) return text;
    return text + format(": median %.1f dB, worst %.1f dB, largest error %.3g", t.predicted.psnr_median_db,
                         t.predicted.psnr_worst_db, t.predicted.max_abs_error);
}

// Chooses view `view`'s spacings for the scene's target; 0 and the plan in *info, or 2 when the
// bytes cannot meet it.
int plan_to_target(SlabBuilder &builder, int view, const Options &o, drr_slab_info *info, drr_slab_accuracy *predicted) {
    if (o.check_poses < 1) throw std::invalid_argument("a slab target needs --check-poses of 1 or more");
    const SlabSpec &slab = builder.scene.slab;
    const SlabTarget target{slab.target_psnr_db, slab.target_worst_psnr_db, slab.target_max_error};
    const std::uint64_t limit = o.max_bytes.empty() ? default_target_bytes : parse_bytes(o.max_bytes);
    std::printf("view %d: choosing the spacings for %s within %.1f MiB%s, by a pilot at %d poses on the scene's CT\n",
                view, target_text(target).c_str(), mib(limit), o.max_bytes.empty() ? " (no --max-bytes)" : "",
                o.check_poses);
    std::fflush(stdout);
    SlabPilot pilot(builder, view, accuracy_poses(builder.scene.search, o.check_poses, o.seed), o.seed);
    const SamplingPlan plan = plan_sampling(builder, view, target, limit, pilot);
    for (const SamplingTrial &t : plan.trials)
        if (t.measured) std::printf("  %s%s\n", trial_text(t).c_str(), t.meets ? ": meets" : "");
    if (!plan.found) {
        std::fprintf(stderr,
                     "drr-slab: view %d cannot reach %s within %.1f MiB on this CT; best reachable: %s (a larger "
                     "--max-bytes, a smaller search space or a lower target)\n",
                     view, target_text(target).c_str(), mib(limit),
                     (std::string(plan.chosen.measured ? "" : "nothing fits; the smallest slab tried, ") + trial_text(plan.chosen))
                         .c_str());
        return 2;
    }
    std::printf("view %d: chosen %s (predicted)\n", view, trial_text(plan.chosen).c_str());
    *info = builder.plan(view, plan.chosen.focal_mm, plan.chosen.image_mm);
    *predicted = plan.chosen.predicted;
    return 0;
}

int build(const Options &o, const Scene &scene) {
    const int threads = o.threads > 0 ? o.threads : scene.threads;
    SlabBuilder builder(scene, threads);
    std::printf("%s, %zu view%s, %d thread%s\n", builder.ct.description.c_str(), scene.views.size(),
                scene.views.size() == 1 ? "" : "s", threads, threads == 1 ? "" : "s");
    std::vector<drr_slab_info> plans;
    std::vector<drr_slab_accuracy> predicted(scene.views.size());
    for (std::size_t k = 0; k < scene.views.size(); ++k) {
        if (!scene.slab.has_target()) {
            plans.push_back(builder.plan(int(k)));
            continue;
        }
        drr_slab_info info;
        const int status = plan_to_target(builder, int(k), o, &info, &predicted[k]);
        if (status != 0) return status;
        plans.push_back(info);
    }
    print_plan(builder, plans);
    std::fflush(stdout);  // the plan before the progress bar on stderr
    if (!o.max_bytes.empty()) {
        const std::uint64_t limit = parse_bytes(o.max_bytes);
        for (std::size_t k = 0; k < plans.size(); ++k)
            if (plans[k].payload_bytes + DRR_SLAB_HEADER_BYTES > limit) {
                std::fprintf(stderr,
                             "drr-slab: view %zu's slab (%.1f MiB) exceeds --max-bytes %s; coarser sampling "
                             "(slab.focal_mm, slab.image_mm), a 16-bit value type or a smaller search space "
                             "make it smaller\n",
                             k, mib(plans[k].payload_bytes + DRR_SLAB_HEADER_BYTES), o.max_bytes.c_str());
                return 2;
            }
    }
    if (o.plan_only) return 0;

    const auto [shard_index, shard_count] = o.shard.empty() ? std::pair<int, int>{0, 1} : parse_shard(o.shard);
    bool any_missed = false;
    for (std::size_t k = 0; k < plans.size(); ++k) {
        drr_slab_info info = plans[k];
        const std::uint64_t slices = std::uint64_t(info.u.count) * std::uint64_t(info.v.count);
        const std::uint64_t first = slices * std::uint64_t(shard_index) / std::uint64_t(shard_count);
        const std::uint64_t end = slices * std::uint64_t(shard_index + 1) / std::uint64_t(shard_count);
        Progress progress("view " + std::to_string(k), end - first, "slices");
        const std::vector<float> samples = build_slices(builder, info, first, end, &progress);
        progress.finish();
        const std::string path = scene_slab_path(scene, int(k), o.out);
        if (shard_count == 1) {
            const std::vector<unsigned char> payload = encode_payload(samples, &info);
            const SlabBlob blob = make_slab_blob(info, payload.data());
            drr_slab_accuracy accuracy{};
            accuracy.struct_size = sizeof accuracy;
            bool missed_target = false;
            if (o.check_poses > 0) {
                accuracy = measure(builder, int(k), blob, o);
                accuracy.target_psnr_db = scene.slab.target_psnr_db;
                accuracy.target_worst_psnr_db = scene.slab.target_worst_psnr_db;
                accuracy.target_max_error = scene.slab.target_max_error;
                print_accuracy(int(k), accuracy);
                if (scene.slab.has_target()) {
                    std::printf("view %zu: predicted median %.1f dB, worst %.1f dB, largest error %.3g; measured %.1f, "
                                "%.1f, %.3g\n",
                                k, predicted[k].psnr_median_db, predicted[k].psnr_worst_db,
                                predicted[k].max_abs_error, accuracy.psnr_median_db, accuracy.psnr_worst_db,
                                accuracy.max_abs_error);
                    const SlabTarget target{scene.slab.target_psnr_db, scene.slab.target_worst_psnr_db,
                                            scene.slab.target_max_error};
                    if (!meets_target(accuracy, target)) missed_target = true;
                }
            }
            write_slab_file(path, info, payload.data(), &accuracy);
            std::printf("wrote %s\n", path.c_str());
            if (missed_target)
                std::fprintf(stderr, "drr-slab: view %zu's slab misses the target the pilot predicted it to meet (its "
                                     "record says by how much)\n", k);
            any_missed = any_missed || missed_target;
        } else {
            // Shards hold float32 (the U16 scale needs the whole slab, which the merge sees) and
            // name the whole slab's value type, so that the merge needs nothing but them.
            info.scale = 1.0;
            info.shard_index = shard_index;
            info.shard_count = shard_count;
            info.payload_bytes = samples.size() * sizeof(float);
            write_slab_file(shard_path(path, shard_index, shard_count), info, samples.data());
            std::printf("wrote %s\n", shard_path(path, shard_index, shard_count).c_str());
        }
    }
    return any_missed ? 2 : 0;
}

// Whole-slab headers agree on everything but the shard and the payload.
bool same_slab(drr_slab_info a, drr_slab_info b) {
    for (drr_slab_info *p : {&a, &b}) {
        p->shard_index = 0;
        p->payload_bytes = 0;
        p->payload_checksum = 0;
    }
    return std::memcmp(&a, &b, sizeof a) == 0;
}

int merge(const Options &o) {
    if (o.shard_files.empty()) throw std::invalid_argument("--merge needs the shard files");
    if (o.out.empty()) throw std::invalid_argument("--merge needs --out, the merged slab's path");
    std::map<int, std::pair<drr_slab_info, std::string>> shards;
    for (const std::string &path : o.shard_files) {
        drr_slab_info info;
        read_slab_file(path, &info);  // checks the header; the payload is read again below
        if (info.shard_count < 2) throw std::runtime_error(path + ": a whole slab, not a shard");
        if (!shards.empty() && !same_slab(info, shards.begin()->second.first))
            throw std::runtime_error(path + ": a shard of another slab");
        if (!shards.emplace(info.shard_index, std::make_pair(info, path)).second)
            throw std::runtime_error(path + ": shard " + std::to_string(info.shard_index) + " given twice");
    }
    const int count = shards.begin()->second.first.shard_count;
    if (int(shards.size()) != count)
        throw std::runtime_error("have " + std::to_string(shards.size()) + " of " + std::to_string(count) + " shards");
    std::vector<float> samples;
    for (const auto &[index, shard] : shards) {
        drr_slab_info info;
        const SlabBlob blob = read_slab_file(shard.second, &info);
        if (blob.size() < DRR_SLAB_HEADER_BYTES + info.payload_bytes)
            throw std::runtime_error(shard.second + ": truncated");
        std::uint64_t sum = 0;
        check(drr_slab_checksum(blob.payload(), std::size_t(info.payload_bytes), &sum), "drr_slab_checksum");
        if (sum != info.payload_checksum) throw std::runtime_error(shard.second + ": payload checksum mismatch");
        const auto *values = reinterpret_cast<const float *>(blob.payload());
        samples.insert(samples.end(), values, values + info.payload_bytes / sizeof(float));
    }
    drr_slab_info whole = shards.begin()->second.first;
    whole.shard_index = 0;
    whole.shard_count = 1;
    const std::vector<unsigned char> payload = encode_payload(samples, &whole);
    write_slab_file(o.out, whole, payload.data());
    std::printf("merged %d shards into %s (%s, %.1f MiB); not measured yet: drr-slab --scene SCENE --measure %s\n",
                count, o.out.c_str(), slab_value_type_name(whole.value_type),
                mib(whole.payload_bytes + DRR_SLAB_HEADER_BYTES), o.out.c_str());
    return 0;
}

// Measures a slab file built for one of the scene's views (the one it attaches to) and writes
// the record into its header.
int measure_file(const Options &o, const Scene &scene) {
    if (o.check_poses < 1) throw std::invalid_argument("--measure needs --check-poses of 1 or more");
    SlabBuilder builder(scene, o.threads > 0 ? o.threads : scene.threads);
    drr_slab_info info;
    const SlabBlob blob = read_slab_file(o.measure, &info);
    for (int k = 0; k < int(scene.views.size()); ++k) {
        const drr_status status = drr_attach_slab(builder.session.context(), k, blob.data(), blob.size());
        if (status == DRR_ERR_MISMATCH) continue;
        check(status, "drr_attach_slab (" + o.measure + ")");
        // The record it had, read before the slab is measured (from the blob: the file's bytes).
        drr_slab_accuracy before{};
        before.struct_size = sizeof before;
        check(drr_slab_read_accuracy(blob.data(), blob.size(), &before), "drr_slab_read_accuracy (" + o.measure + ")");
        drr_slab_accuracy accuracy = measure_attached(builder, k, o);
        // How the samples were made and what they were planned for are the slab's, when it said
        // so; else the scene's (a merged slab has no record: its shards came from this scene).
        if (before.poses > 0) {
            accuracy.fit_supersample = before.fit_supersample;
            accuracy.target_psnr_db = before.target_psnr_db;
            accuracy.target_worst_psnr_db = before.target_worst_psnr_db;
            accuracy.target_max_error = before.target_max_error;
        } else {
            accuracy.target_psnr_db = scene.slab.target_psnr_db;
            accuracy.target_worst_psnr_db = scene.slab.target_worst_psnr_db;
            accuracy.target_max_error = scene.slab.target_max_error;
            std::printf("no record in %s: samples taken as made as the scene says (fit_supersample %d)\n",
                        o.measure.c_str(), scene.slab.fit_supersample);
        }
        print_accuracy(k, accuracy);
        write_slab_accuracy_file(o.measure, accuracy);
        std::printf("recorded in %s\n", o.measure.c_str());
        return 0;
    }
    throw std::runtime_error(o.measure + ": made for no view of this scene's CT and views (drr_attach_slab: " +
                             drr_status_string(DRR_ERR_MISMATCH) + ")");
}

int run(const Options &o) {
    if (!o.info.empty()) {
        std::fputs(describe_slab(read_slab_header_file(o.info)).c_str(), stdout);
        // A record this build cannot read (a later version, or refused) does not make the slab,
        // which attaches without it, unreadable here.
        try {
            std::fputs(describe_accuracy(read_slab_accuracy_file(o.info)).c_str(), stdout);
        } catch (const std::runtime_error &e) {
            std::printf("accuracy         not shown: %s\n", e.what());
        }
        return 0;
    }
    if (o.merge) return merge(o);
    if (!o.shard_files.empty())
        throw std::invalid_argument("file arguments (" + o.shard_files.front() + ") go with --merge only");
    const Scene scene = o.scene.empty() ? default_scene() : load_scene(o.scene);
    if (!o.measure.empty()) return measure_file(o, scene);
    if (!(scene.features & DRR_FEATURE_LIGHTFIELD))
        std::fprintf(stderr, "drr-slab: note: the scene's methods do not list lightfield\n");
    const std::string pattern = o.out.empty() ? scene.slab.file : o.out;
    if (scene.views.size() > 1 && pattern.find("{view}") == std::string::npos)
        throw std::invalid_argument("slab path " + pattern + " has no {view}: the scene's " +
                                    std::to_string(scene.views.size()) + " views would overwrite each other");
    return build(o, scene);
}

}  // namespace

int main(int argc, char **argv) {
    Options o;
    CLI::App app{
        "drr-slab: builds the light slab of each view of a scene with exact (Siddon) ray casting; the same "
        "file bytes for any thread count. Prints the planned sizes first."};
    app.add_option("--scene", o.scene, "scene file (JSON, see docs/tools.md); without it, the default scene")
        ->check(CLI::ExistingFile);
    app.add_option("-o,--out", o.out, "slab path, {view} replaced by the view index (default: the scene's slab.file)");
    app.add_option("--threads", o.threads, "worker threads (default: the scene's)")->check(CLI::Range(1, 256));
    app.add_option("--max-bytes", o.max_bytes, "refuse (exit 2) a slab file larger than this (e.g. 512MiB)");
    app.add_option("--shard", o.shard, "K/N: build only shard K of N (slices split evenly), as OUT.shardKofN");
    app.add_flag("--plan", o.plan_only, "print the planned slab and context sizes, build nothing");
    app.add_option("--info", o.info, "print the header of this slab file and exit")->check(CLI::ExistingFile);
    app.add_option("--check-poses", o.check_poses,
                   "poses at which each built slab is measured against Siddon on the scene's CT (centre, faces, "
                   "corners, random), recorded in its header; 0: not measured")
        ->capture_default_str()
        ->check(CLI::Range(0, 100000));
    app.add_option("--seed", o.seed, "seed of the random poses and corners measured")->capture_default_str();
    app.add_option("--measure", o.measure,
                   "measure this slab file (built for a view of --scene) and write the record into its header")
        ->check(CLI::ExistingFile);
    app.add_flag("--merge", o.merge, "merge the shard files given after the options into --out (the scene is in them)");
    app.add_option("shards", o.shard_files, "shard files, with --merge");
    return drr::tools::parse_and_run(app, argc, argv, "drr-slab", [&] { return run(o); });
}
