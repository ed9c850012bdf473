// SPDX-License-Identifier: Apache-2.0
// drr-sweep: the error-against-run-time report. For a scene's view, a sweep of slab samplings and
// value types: slab bytes, build time, light-field ms per DRR and error against the exact
// (Siddon) DRR at random poses inside the search space, with the Siddon and trilinear points
// beside them. Writes a Markdown table (stdout), a CSV and an SVG plot of error against time.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <thread>

#include <CLI/CLI.hpp>

#include "common/image_error.hpp"
#include "common/median.hpp"
#include "common/parse.hpp"
#include "common/scene.hpp"
#include "common/session.hpp"
#include "common/slab_build.hpp"
#include "common/slab_file.hpp"
#include "common/tool_main.hpp"
#include "report/svg_plot.hpp"
#include "tools/machine.hpp"

namespace {

using namespace drr::tools;
using Clock = std::chrono::steady_clock;

struct Options {
    std::string scene;
    int view = 0;
    std::string samplings = "20/2,10/2,20/1,10/1,7/1";
    std::string types = "f32,f16,u16";
    int poses = 16;
    int repeats = 3;
    int threads = 0;
    unsigned seed = 1;
    std::string csv;
    std::string svg;
    std::string markdown;
};

struct Sampling {
    double focal_mm, image_mm;
};

// One point of the report.
struct Row {
    std::string method;      // "lightfield", "siddon", "trilinear"
    std::string value_type;  // slab value type, or "-"
    Sampling sampling{0, 0};
    double slab_mib = 0.0;
    double build_s = 0.0;
    double ms = 0.0;  // median ms per DRR over the poses
    double rmse = 0.0, max_abs = 0.0, relative = 0.0;
    double psnr_median = 0.0, psnr_worst = 0.0;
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

// Poses drawn uniformly from the search space, the same for every run with the same seed.
std::vector<drr_pose> random_poses(const drr_search_space &s, int count, unsigned seed) {
    std::mt19937_64 random(seed);
    std::vector<drr_pose> poses;
    for (int p = 0; p < count; ++p) {
        double x[6];
        for (int k = 0; k < 6; ++k) x[k] = std::uniform_real_distribution<double>(s.lo[k], s.hi[k])(random);
        poses.push_back(drr_pose{x[0], x[1], x[2], x[3], x[4], x[5]});
    }
    return poses;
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
    return format("%g / %g", r.sampling.focal_mm, r.sampling.image_mm);
}

std::string markdown_table(const std::vector<Row> &rows, double siddon_ms) {
    std::string out =
        "| method | value type | focal / image mm | slab MiB | build s | ms per DRR | x faster than Siddon | RMSE | "
        "max abs error | RMSE / range | PSNR dB (median, worst) |\n"
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const Row &r : rows) {
        const bool slab = r.method == "lightfield";
        out += "| " + r.method + " | " + r.value_type + " | " + sampling_text(r) + " | " +
               (slab ? format("%.0f", r.slab_mib) : "-") + " | " + (slab ? format("%.1f", r.build_s) : "-") + " | " +
               format("%.2f", r.ms) + " | " + format("%.1f", siddon_ms / r.ms) + " | " +
               (r.method == "siddon" ? std::string("reference | - | - | -")
                                     : format("%.2e | %.2e | %.2e | %.1f, %.1f", r.rmse, r.max_abs, r.relative,
                                              r.psnr_median, r.psnr_worst)) +
               " |\n";
    }
    return out;
}

void write_csv(const std::string &path, const std::vector<Row> &rows) {
    std::ofstream out(path);
    if (!out) throw std::runtime_error(path + ": cannot create");
    out << "method,value_type,focal_mm,image_mm,slab_mib,build_s,ms_per_drr,rmse,max_abs,relative_rmse,psnr_median_db,"
           "psnr_worst_db\n";
    for (const Row &r : rows) {
        char line[512];
        std::snprintf(line, sizeof line, "%s,%s,%g,%g,%.3f,%.3f,%.4f,%.6e,%.6e,%.6e,%.3f,%.3f\n", r.method.c_str(),
                      r.value_type.c_str(), r.sampling.focal_mm, r.sampling.image_mm, r.slab_mib, r.build_s, r.ms,
                      r.rmse, r.max_abs, r.relative, r.psnr_median, r.psnr_worst);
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

int run(const Options &o) {
    const Scene scene = o.scene.empty() ? default_scene() : load_scene(o.scene);
    if (o.view < 0 || o.view >= int(scene.views.size())) throw std::invalid_argument("--view outside the scene");
    const int threads = o.threads > 0 ? o.threads : scene.threads;
    SlabBuilder builder(scene, threads);
    // The rendering context holds the reported view once per value type, so that the slabs of one
    // sampling are attached side by side and raced against each other.
    const std::vector<std::string> types = split_list(o.types);
    Scene rendering = scene;
    rendering.threads = threads;
    rendering.features = DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR | DRR_FEATURE_LIGHTFIELD;
    rendering.slab.loaded = false;
    rendering.views.assign(types.size(), scene.views[std::size_t(o.view)]);
    Session session(scene_config(rendering, 0));
    session.set_volume(builder.ct.volume, builder.isocenter.data());
    for (std::size_t k = 0; k < rendering.views.size(); ++k) session.set_view(int(k), rendering.views[k]);

    const std::vector<drr_pose> poses = random_poses(scene.search, o.poses, o.seed);
    std::vector<Row> rows;
    std::vector<Contender> exact{{0, DRR_METHOD_SIDDON}, {0, DRR_METHOD_TRILINEAR}};
    race(session, poses, o.repeats, &exact);
    const std::vector<std::vector<float>> &reference = exact[0].images;
    Row siddon{"siddon", "-"};
    siddon.ms = exact[0].ms;
    rows.push_back(siddon);
    Row trilinear{"trilinear", "-"};
    trilinear.ms = exact[1].ms;
    add_errors(exact[1].images, reference, &trilinear);
    rows.push_back(trilinear);

    for (const Sampling &sampling : parse_samplings(o.samplings)) {
        drr_slab_info planned;
        check(drr_slab_plan(builder.session.context(), o.view, &scene.search, sampling.focal_mm, sampling.image_mm,
                            DRR_SLAB_F32, &planned),
              "drr_slab_plan");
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
            Row row{"lightfield", types[k], sampling};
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
            rows.push_back(sampled[k]);
        }
    }

    const drr_view &v = scene.views[std::size_t(o.view)];
    char heading[512];
    std::snprintf(heading, sizeof heading,
                  "%s, view %d (%dx%d), %d random poses in the search space (seed %u), %d thread%s, median of %d "
                  "renders per pose; %s",
                  builder.ct.description.c_str(), o.view, v.cols, v.rows, o.poses, o.seed, threads,
                  threads == 1 ? "" : "s", o.repeats, drr::bench::describe_machine().c_str());
    const std::string table =
        std::string("### Error against run time\n\n") + heading + "\n\n" + markdown_table(rows, siddon.ms);
    std::fputs(table.c_str(), stdout);
    if (!o.markdown.empty()) {
        std::ofstream out(o.markdown);
        out << table;
        if (!out) throw std::runtime_error(o.markdown + ": write failed");
    }
    if (!o.csv.empty()) write_csv(o.csv, rows);
    if (!o.svg.empty()) write_plot(o.svg, rows, siddon.ms, "Light-field DRR error against time per DRR");
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    Options o;
    CLI::App app{
        "drr-sweep: error against run time of light-field DRRs over slab samplings and value types, with "
        "the Siddon and trilinear points beside them."};
    app.add_option("--scene", o.scene, "scene file (JSON); without it, the default scene")->check(CLI::ExistingFile);
    app.add_option("--view", o.view, "view of the scene")->capture_default_str();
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
