// SPDX-License-Identifier: Apache-2.0
// drr-sweep: the error-against-run-time report. For each view of one or more scenes, a sweep of
// slab samplings and value types: slab bytes, build time, light-field ms per DRR and error against
// the exact (Siddon) DRR at random poses inside the search space, with the Siddon and trilinear
// points beside them; optionally every method's error against a supersampled trilinear
// reference too, which tells interpolation error from the voxel staircase that Siddon's exact walk
// draws. Writes a Markdown table per view (stdout), a summary over the views when there are
// several, a CSV and an SVG plot of error against time.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>
#include <tuple>

#include <CLI/CLI.hpp>

#include "common/image_error.hpp"
#include "common/median.hpp"
#include "common/parse.hpp"
#include "common/scene.hpp"
#include "common/session.hpp"
#include "common/slab_accuracy.hpp"
#include "common/slab_build.hpp"
#include "common/slab_file.hpp"
#include "common/tool_main.hpp"
#include "report/svg_plot.hpp"
#include "tools/machine.hpp"

namespace {

using namespace drr::tools;
using Clock = std::chrono::steady_clock;

struct Options {
    std::vector<std::string> scenes;
    std::string views = "0";
    std::string samplings = "20/2,10/2,20/1,10/1,7/1";
    std::string types = "f32,f16,u16";
    int poses = 16;
    int repeats = 3;
    int threads = 0;
    unsigned seed = 1;
    double reference_step_mm = 0.0;  // > 0: also the error against trilinear at this step
    int fit_supersample = -1;        // >= 0: instead of the scenes' slab.fit_supersample
    std::string csv;
    std::string svg;
    std::string markdown;
};

struct Sampling {
    double focal_mm, image_mm;
};

// One point of the report.
struct Row {
    std::string scene;  // the scene file ("default" for the built-in one)
    int view = 0;
    std::string method;      // "lightfield", "siddon", "trilinear"
    std::string value_type;  // slab value type, or "-"
    Sampling sampling{0, 0};
    int fit = 0;  // slab.fit_supersample of the light field's slab
    double slab_mib = 0.0;
    double build_s = 0.0;
    double ms = 0.0;  // median ms per DRR over the poses
    double rmse = 0.0, max_abs = 0.0, relative = 0.0;
    double psnr_median = 0.0, psnr_worst = 0.0;
    // Against the supersampled trilinear reference (NaN without one).
    double ref_psnr_median = std::nan(""), ref_psnr_worst = std::nan("");
};

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

std::vector<Sampling> parse_samplings(const std::string &text) {
    std::vector<Sampling> out;
    std::size_t at = 0;
    while (at <= text.size()) {
        const std::size_t comma = std::min(text.find(',', at), text.size());
        const std::string item = text.substr(at, comma - at);
        double focal = 0, image = 0;
        char tail = 0;
        if (std::sscanf(item.c_str(), "%lf/%lf%c", &focal, &image, &tail) != 2 || !(focal > 0) || !(image > 0))
            throw std::invalid_argument("--samplings: '" + item + "' is not FOCAL_MM/IMAGE_MM");
        out.push_back({focal, image});
        at = comma + 1;
    }
    return out;
}

// One way of rendering raced against others: a view of the session and a method.
struct Contender {
    int view;
    int32_t method;
    double ms = 0.0;                              // median over poses of each pose's median ms per DRR
    std::vector<std::vector<float>> images = {};  // per pose, from the last round
};

// Renders every pose `repeats` times with each contender in turn, interleaved, so that a slow
// spell of the shared machine falls on all of them alike.
void race(Session &session, const std::vector<drr_pose> &poses, int repeats, std::vector<Contender> *contenders) {
    std::vector<std::vector<std::vector<double>>> ms(contenders->size(),
                                                     std::vector<std::vector<double>>(poses.size()));
    for (Contender &c : *contenders) c.images.assign(poses.size(), {});
    for (int r = 0; r < repeats; ++r)
        for (std::size_t p = 0; p < poses.size(); ++p)
            for (std::size_t k = 0; k < contenders->size(); ++k) {
                Contender &c = (*contenders)[k];
                const auto start = Clock::now();
                session.render(c.view, c.method, poses[p], c.images[p]);
                ms[k][p].push_back(1000.0 * seconds_since(start));
            }
    for (std::size_t k = 0; k < contenders->size(); ++k) {
        std::vector<double> per_pose;
        for (const std::vector<double> &times : ms[k]) per_pose.push_back(median(times));
        (*contenders)[k].ms = median(per_pose);
    }
}

// PSNR median and worst of `images` against `reference`, pose by pose.
std::pair<double, double> psnr_of(const std::vector<std::vector<float>> &images,
                                  const std::vector<std::vector<float>> &reference) {
    std::vector<double> psnr;
    for (std::size_t p = 0; p < images.size(); ++p) psnr.push_back(image_error(images[p], reference[p]).psnr_db);
    return {median(psnr), *std::min_element(psnr.begin(), psnr.end())};
}

void add_reference_errors(const std::vector<std::vector<float>> &images,
                          const std::vector<std::vector<float>> &smooth, Row *row) {
    if (smooth.empty()) return;
    std::tie(row->ref_psnr_median, row->ref_psnr_worst) = psnr_of(images, smooth);
}

void add_errors(const std::vector<std::vector<float>> &images, const std::vector<std::vector<float>> &reference,
                Row *row) {
    std::vector<double> rmse, relative, psnr;
    for (std::size_t p = 0; p < images.size(); ++p) {
        const ImageError e = image_error(images[p], reference[p]);
        rmse.push_back(e.rmse);
        relative.push_back(e.relative());
        psnr.push_back(e.psnr_db);
        row->max_abs = std::max(row->max_abs, e.max_abs);
    }
    row->rmse = median(rmse);
    row->relative = median(relative);
    row->psnr_median = median(psnr);
    row->psnr_worst = *std::min_element(psnr.begin(), psnr.end());
}

std::string sampling_text(const Row &r) {
    if (r.method != "lightfield") return "-";
    return format("%g / %g", r.sampling.focal_mm, r.sampling.image_mm) + (r.fit >= 2 ? format(" fit %d", r.fit) : "");
}

std::string markdown_table(const std::vector<Row> &rows, double siddon_ms, double reference_step_mm) {
    const bool smooth = reference_step_mm > 0.0;
    std::string out =
        "| method | value type | focal / image mm | slab MiB | build s | ms per DRR | x faster than Siddon | RMSE | "
        "max abs error | RMSE / range | PSNR dB (median, worst) |" +
        (smooth ? format(" PSNR dB against trilinear at %g mm (median, worst) |", reference_step_mm) : std::string()) +
        "\n|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|" + (smooth ? "---:|" : "") + "\n";
    for (const Row &r : rows) {
        const bool slab = r.method == "lightfield";
        out += "| " + r.method + " | " + r.value_type + " | " + sampling_text(r) + " | " +
               (slab ? format("%.0f", r.slab_mib) : "-") + " | " + (slab ? format("%.1f", r.build_s) : "-") + " | " +
               format("%.2f", r.ms) + " | " + format("%.1f", siddon_ms / r.ms) + " | " +
               (r.method == "siddon" ? std::string("reference | - | - | -")
                                     : format("%.2e | %.2e | %.2e | %.1f, %.1f", r.rmse, r.max_abs, r.relative,
                                              r.psnr_median, r.psnr_worst)) +
               " |" + (smooth ? format(" %.1f, %.1f |", r.ref_psnr_median, r.ref_psnr_worst) : std::string()) + "\n";
    }
    return out;
}

// One row per view of the report: its first light-field row (the first sampling and value
// type) beside Siddon and trilinear.
std::string summary_table(const std::vector<Row> &rows, double reference_step_mm) {
    const bool smooth = reference_step_mm > 0.0;
    std::string out = "| scene | view | slab | slab MiB | light field ms | Siddon ms | trilinear ms | light field PSNR dB "
                      "(median, worst) | trilinear PSNR dB |" +
                      std::string(smooth ? " light field / Siddon / trilinear against the smooth reference, median dB |"
                                         : "") +
                      "\n|---|---:|---|---:|---:|---:|---:|---:|---:|" + (smooth ? "---:|" : "") + "\n";
    for (std::size_t k = 0; k < rows.size(); ++k) {
        if (rows[k].method != "siddon") continue;
        const Row &siddon = rows[k];
        const Row *trilinear = nullptr, *light = nullptr;
        for (std::size_t j = k + 1; j < rows.size() && rows[j].method != "siddon"; ++j) {
            if (rows[j].method == "trilinear" && trilinear == nullptr) trilinear = &rows[j];
            if (rows[j].method == "lightfield" && light == nullptr) light = &rows[j];
        }
        if (trilinear == nullptr || light == nullptr) continue;
        out += "| " + siddon.scene + " | " + std::to_string(siddon.view) + " | " + light->value_type + " " +
               sampling_text(*light) + " | " + format("%.0f", light->slab_mib) + " | " + format("%.2f", light->ms) +
               " | " + format("%.1f", siddon.ms) + " | " + format("%.1f", trilinear->ms) + " | " +
               format("%.1f, %.1f", light->psnr_median, light->psnr_worst) + " | " +
               format("%.1f, %.1f", trilinear->psnr_median, trilinear->psnr_worst) + " |" +
               (smooth ? format(" %.1f / %.1f / %.1f |", light->ref_psnr_median, siddon.ref_psnr_median,
                                trilinear->ref_psnr_median)
                       : std::string()) +
               "\n";
    }
    return out;
}

void write_csv(const std::string &path, const std::vector<Row> &rows) {
    std::ofstream out(path);
    if (!out) throw std::runtime_error(path + ": cannot create");
    out << "method,value_type,focal_mm,image_mm,slab_mib,build_s,ms_per_drr,rmse,max_abs,relative_rmse,psnr_median_db,"
           "psnr_worst_db,scene,view,ref_psnr_median_db,ref_psnr_worst_db,fit_supersample\n";
    for (const Row &r : rows) {
        char line[1024];
        std::snprintf(line, sizeof line, "%s,%s,%g,%g,%.3f,%.3f,%.4f,%.6e,%.6e,%.6e,%.3f,%.3f,%s,%d,%.3f,%.3f,%d\n",
                      r.method.c_str(), r.value_type.c_str(), r.sampling.focal_mm, r.sampling.image_mm, r.slab_mib,
                      r.build_s, r.ms, r.rmse, r.max_abs, r.relative, r.psnr_median, r.psnr_worst, r.scene.c_str(),
                      r.view, r.ref_psnr_median, r.ref_psnr_worst, r.fit);
        out << line;
    }
    if (!out) throw std::runtime_error(path + ": write failed");
}

// Error against time, one curve per value type through its samplings in the order of slab size
// (so the curve shows what a bigger slab buys: lower error at about the same time). The types of
// one sampling share their error (to three digits) and nearly their time, so one label per
// sampling, at its rightmost point, gives the sampling and every type's slab size.
void write_plot(const std::string &path, const std::vector<Row> &rows, double siddon_ms, const std::string &title) {
    drr::report::PlotSpec plot;
    plot.title = title;
    plot.x_label = "ms per DRR (log)";
    plot.y_label = "RMSE against Siddon, line-integral units (log)";
    plot.width = 1000;
    plot.height = 700;
    std::vector<const Row *> rightmost;  // per sampling, the row that carries the label
    std::vector<std::string> labels;
    for (const Row &r : rows) {
        if (r.method != "lightfield") continue;
        std::size_t k = 0;
        while (k < rightmost.size() && !(rightmost[k]->sampling.focal_mm == r.sampling.focal_mm &&
                                         rightmost[k]->sampling.image_mm == r.sampling.image_mm))
            ++k;
        if (k == rightmost.size()) {
            rightmost.push_back(&r);
            labels.push_back(format("%g/%g mm:", r.sampling.focal_mm, r.sampling.image_mm));
        }
        if (r.ms > rightmost[k]->ms) rightmost[k] = &r;
        labels[k] += format(" %s %.0f", r.value_type.c_str(), r.slab_mib);
    }
    for (const char *type : {"f32", "f16", "u16"}) {
        drr::report::PlotSeries series{std::string("light field, ") + type, {}, true, false};
        std::vector<const Row *> by_size;
        for (const Row &r : rows)
            if (r.method == "lightfield" && r.value_type == type) by_size.push_back(&r);
        std::stable_sort(by_size.begin(), by_size.end(),
                         [](const Row *a, const Row *b) { return a->slab_mib < b->slab_mib; });
        for (const Row *r : by_size) {
            std::string label;
            for (std::size_t k = 0; k < rightmost.size(); ++k)
                if (rightmost[k] == r) label = labels[k] + " MiB";
            series.points.push_back({r->ms, r->rmse, label});
        }
        if (!series.points.empty()) plot.series.push_back(series);
    }
    for (const Row &r : rows)
        if (r.method == "trilinear") plot.series.push_back({"trilinear", {{r.ms, r.rmse, "trilinear"}}, false, true});
    plot.x_marks.push_back({siddon_ms, format("Siddon (the reference) %.1f ms", siddon_ms)});
    plot.x_marks.push_back({3.0, "3 ms target"});
    drr::report::write_svg_plot(path, plot);
}

// The smooth reference of every pose: trilinear at reference_step_mm, in a context of its own.
std::vector<std::vector<float>> smooth_reference(const Scene &scene, const SlabBuilder &builder, int view,
                                                 const std::vector<drr_pose> &poses, int threads, double step_mm) {
    Scene smooth = scene;
    smooth.threads = threads;
    smooth.features = DRR_FEATURE_TRILINEAR;
    smooth.trilinear_step_mm = step_mm;
    smooth.views.assign(1, scene.views[std::size_t(view)]);
    Session session(scene_config(smooth, 0));
    session.set_volume(builder.ct.volume, builder.isocenter.data());
    session.set_view(0, smooth.views[0]);
    std::vector<std::vector<float>> images(poses.size());
    for (std::size_t p = 0; p < poses.size(); ++p) session.render(0, DRR_METHOD_TRILINEAR, poses[p], images[p]);
    return images;
}

// The report's rows for one view of a scene; its table (Markdown) in *table.
std::vector<Row> sweep_view(const Options &o, const Scene &scene, const std::string &name, SlabBuilder &builder,
                            int view, std::string *table) {
    const int threads = o.threads > 0 ? o.threads : scene.threads;
    // The rendering context holds the reported view once per value type, so that the slabs of one
    // sampling are attached side by side and raced against each other.
    const std::vector<std::string> types = split_list(o.types);
    Scene rendering = scene;
    rendering.threads = threads;
    rendering.features = DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR | DRR_FEATURE_LIGHTFIELD;
    rendering.slab.loaded = false;
    rendering.views.assign(types.size(), scene.views[std::size_t(view)]);
    Session session(scene_config(rendering, 0));
    session.set_volume(builder.ct.volume, builder.isocenter.data());
    for (std::size_t k = 0; k < rendering.views.size(); ++k) session.set_view(int(k), rendering.views[k]);

    const std::vector<drr_pose> poses = random_poses(scene.search, o.poses, o.seed);
    const std::vector<std::vector<float>> smooth =
        o.reference_step_mm > 0.0 ? smooth_reference(scene, builder, view, poses, threads, o.reference_step_mm)
                                  : std::vector<std::vector<float>>{};
    std::vector<Row> rows;
    std::vector<Contender> exact{{0, DRR_METHOD_SIDDON}, {0, DRR_METHOD_TRILINEAR}};
    race(session, poses, o.repeats, &exact);
    const std::vector<std::vector<float>> &reference = exact[0].images;
    Row siddon{name, view, "siddon", "-"};
    siddon.ms = exact[0].ms;
    add_reference_errors(reference, smooth, &siddon);
    rows.push_back(siddon);
    Row trilinear{name, view, "trilinear", "-"};
    trilinear.ms = exact[1].ms;
    add_errors(exact[1].images, reference, &trilinear);
    add_reference_errors(exact[1].images, smooth, &trilinear);
    rows.push_back(trilinear);

    for (const Sampling &sampling : parse_samplings(o.samplings)) {
        const drr_slab_info planned = builder.plan(view, sampling.focal_mm, sampling.image_mm);
        const auto start = Clock::now();
        const std::uint64_t slices = std::uint64_t(planned.u.count) * std::uint64_t(planned.v.count);
        Progress progress(format("slab %g/%g mm", sampling.focal_mm, sampling.image_mm), slices, "slices");
        const std::vector<float> samples = build_slices(builder, planned, 0, slices, &progress);
        progress.finish();
        const double build_s = seconds_since(start);
        std::vector<SlabBlob> blobs;
        std::vector<Contender> lightfields;
        std::vector<Row> sampled;
        for (std::size_t k = 0; k < types.size(); ++k) {
            drr_slab_info info = planned;
            info.value_type = slab_value_type_from_name(types[k]);
            const auto encode_start = Clock::now();
            const std::vector<unsigned char> payload = encode_payload(samples, &info);
            blobs.push_back(make_slab_blob(info, payload.data()));
            Row row{name, view, "lightfield", types[k], sampling, scene.slab.fit_supersample};
            row.build_s = build_s + seconds_since(encode_start);
            row.slab_mib = double(blobs.back().size()) / 1048576.0;
            check(drr_attach_slab(session.context(), int(k), blobs.back().data(), blobs.back().size()),
                  "drr_attach_slab");
            lightfields.push_back({int(k), DRR_METHOD_LIGHTFIELD});
            sampled.push_back(row);
        }
        race(session, poses, o.repeats, &lightfields);
        for (std::size_t k = 0; k < types.size(); ++k) {
            check(drr_detach_slab(session.context(), int(k)), "drr_detach_slab");
            sampled[k].ms = lightfields[k].ms;
            add_errors(lightfields[k].images, reference, &sampled[k]);
            add_reference_errors(lightfields[k].images, smooth, &sampled[k]);
            rows.push_back(sampled[k]);
        }
    }

    const drr_view &v = scene.views[std::size_t(view)];
    char heading[768];
    std::snprintf(heading, sizeof heading,
                  "%s, view %d (%dx%d), %d random poses in the search space (seed %u), %d thread%s, median of %d "
                  "renders per pose%s; %s",
                  builder.ct.description.c_str(), view, v.cols, v.rows, o.poses, o.seed, threads,
                  threads == 1 ? "" : "s", o.repeats,
                  o.reference_step_mm > 0.0
                      ? format("; smooth reference: trilinear at a %g mm step", o.reference_step_mm).c_str()
                      : "",
                  drr::bench::describe_machine().c_str());
    *table = "### " + name + ", view " + std::to_string(view) + "\n\n" + heading + "\n\n" +
             markdown_table(rows, siddon.ms, o.reference_step_mm);
    return rows;
}

std::vector<int> views_of(const std::string &text, const Scene &scene, const std::string &name) {
    std::vector<int> views;
    if (text == "all") {
        for (int k = 0; k < int(scene.views.size()); ++k) views.push_back(k);
        return views;
    }
    for (const std::string &item : split_list(text)) {
        std::size_t used = 0;
        int k = -1;
        try {
            k = std::stoi(item, &used);
        } catch (const std::exception &) {
            used = 0;
        }
        if (used != item.size() || k < 0 || k >= int(scene.views.size()))
            throw std::invalid_argument("--views: '" + item + "' is not a view of " + name);
        views.push_back(k);
    }
    if (views.empty()) throw std::invalid_argument("--views: none given");
    return views;
}

// Over several views: each view's first light-field point and its trilinear point, median PSNR
// against Siddon over ms per DRR, one series per scene and method.
void write_summary_plot(const std::string &path, const std::vector<Row> &rows) {
    drr::report::PlotSpec plot;
    plot.title = "Light field and trilinear against Siddon, per scene and view";
    plot.x_label = "ms per DRR (log)";
    plot.y_label = "median PSNR against Siddon, dB";
    plot.log_y = false;
    plot.width = 1000;
    plot.height = 700;
    std::vector<std::string> scenes;
    for (const Row &r : rows)
        if (std::find(scenes.begin(), scenes.end(), r.scene) == scenes.end()) scenes.push_back(r.scene);
    for (const char *method : {"lightfield", "trilinear"})
        for (const std::string &scene : scenes) {
            drr::report::PlotSeries series{std::string(method == std::string("lightfield") ? "light field, " : "trilinear, ") +
                                               scene,
                                           {}, false, false};
            int last_view = -1;
            for (const Row &r : rows)
                if (r.scene == scene && r.method == method && r.view != last_view) {
                    series.points.push_back({r.ms, r.psnr_median, "view " + std::to_string(r.view)});
                    last_view = r.view;
                }
            if (!series.points.empty()) plot.series.push_back(series);
        }
    plot.x_marks.push_back({3.0, "3 ms target"});
    plot.y_marks.push_back({45.0, "45 dB target"});
    drr::report::write_svg_plot(path, plot);
}

int run(const Options &o) {
    const std::vector<std::string> scenes = o.scenes.empty() ? std::vector<std::string>{""} : o.scenes;
    std::vector<Row> rows;
    std::string text = "## Error against run time\n\n";
    std::fputs(text.c_str(), stdout);
    double siddon_ms = 0.0;
    for (const std::string &path : scenes) {
        Scene scene = path.empty() ? default_scene() : load_scene(path);
        if (o.fit_supersample >= 0) scene.slab.fit_supersample = o.fit_supersample;
        const std::string name = path.empty() ? "default" : std::filesystem::path(path).stem().string();
        const std::vector<int> views = views_of(o.views, scene, name);
        SlabBuilder builder(scene, o.threads > 0 ? o.threads : scene.threads);
        for (const int view : views) {
            std::string table;
            const std::vector<Row> view_rows = sweep_view(o, scene, name, builder, view, &table);
            siddon_ms = view_rows.front().ms;
            rows.insert(rows.end(), view_rows.begin(), view_rows.end());
            std::fputs((table + "\n").c_str(), stdout);
            std::fflush(stdout);
            text += table + "\n";
        }
    }
    const bool several = rows.size() > 0 && (scenes.size() > 1 || split_list(o.views).size() > 1 || o.views == "all");
    if (several) {
        const std::string summary = "### Summary\n\n" + summary_table(rows, o.reference_step_mm);
        std::fputs(summary.c_str(), stdout);
        text += summary;
    }
    if (!o.markdown.empty()) {
        std::ofstream out(o.markdown);
        out << text;
        if (!out) throw std::runtime_error(o.markdown + ": write failed");
    }
    if (!o.csv.empty()) write_csv(o.csv, rows);
    if (!o.svg.empty()) {
        if (several)
            write_summary_plot(o.svg, rows);
        else
            write_plot(o.svg, rows, siddon_ms, "Light-field DRR error against time per DRR");
    }
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    Options o;
    CLI::App app{
        "drr-sweep: error against run time of light-field DRRs over slab samplings and value types, with "
        "the Siddon and trilinear points beside them."};
    app.add_option("--scene", o.scenes, "scene file (JSON), repeatable; without it, the default scene")
        ->check(CLI::ExistingFile);
    app.add_option("--views", o.views, "views of each scene: indices (0,2) or all")->capture_default_str();
    app.add_option("--reference-step", o.reference_step_mm,
                   "also every method's error against trilinear at this step (mm; e.g. a quarter voxel), which "
                   "separates interpolation from the voxel staircase; 0: not")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 100.0));
    app.add_option("--fit-supersample", o.fit_supersample,
                   "slab samples least-squares fitted to slices R times finer (2..4), or point samples (0); default: "
                   "each scene's slab.fit_supersample")
        ->check(CLI::Range(0, 4));
    app.add_option("--samplings", o.samplings, "FOCAL_MM/IMAGE_MM,...: slab samplings to build")->capture_default_str();
    app.add_option("--types", o.types, "value types: f32,f16,u16")->capture_default_str();
    app.add_option("--poses", o.poses, "random poses in the search space")
        ->capture_default_str()
        ->check(CLI::Range(1, 10000));
    app.add_option("--repeats", o.repeats, "renders per pose (median)")
        ->capture_default_str()
        ->check(CLI::Range(1, 1000));
    app.add_option("--threads", o.threads, "worker threads (default: the scene's)")->check(CLI::Range(1, 256));
    app.add_option("--seed", o.seed, "seed of the random poses")->capture_default_str();
    app.add_option("--csv", o.csv, "also write the rows as CSV");
    app.add_option("--svg", o.svg, "also write the plot of error against time (SVG)");
    app.add_option("--markdown", o.markdown, "also write the Markdown table to this file");
    return drr::tools::parse_and_run(app, argc, argv, "drr-sweep", [&] { return run(o); });
}
