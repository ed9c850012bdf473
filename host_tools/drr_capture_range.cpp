// SPDX-License-Identifier: Apache-2.0
// drr-capture-range: how far from the truth a registration may start and still find it, measured
// as van de Kraats et al. (IEEE TMI 2005) standardised it. Truths are drawn from the scene's
// search space as drr-register-bench draws them, radiographs simulated from them alike; each
// registration starts at a pose whose initial mTRE is drawn evenly over 0..--range-mm (and over
// --range-mm..--beyond-mm for the bin beyond), displaced from the truth in a random direction of
// the 6-D pose space. A registration succeeds when its final mTRE is below 2 mm (and, stricter,
// 1 mm); the capture range is the largest initial mTRE up to which every bin succeeds at least
// 95% of the time. Reports, per method and measure, success by initial-mTRE bin, the capture
// range, the final mTRE of the successes and the time per registration, as Markdown (stdout), a
// CSV of the bins, a CSV of every registration and an SVG plot. The radiographs are this
// library's Siddon DRRs of the truth, or Plastimatch's of the CT that Plastimatch moved to it
// (--radiographs plastimatch: bench/plastimatch_moved.hpp), through the same detector model.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>

#include <CLI/CLI.hpp>

#include "bench/plastimatch_moved.hpp"
#include "common/median.hpp"
#include "common/parse.hpp"
#include "common/pose_error.hpp"
#include "common/progress.hpp"
#include "common/radiograph_model.hpp"
#include "common/register_setup.hpp"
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
    std::string radiographs = "siddon";  // who renders them: siddon (this library) or plastimatch
    std::string work_dir;                // Plastimatch's files
    int starts = 200;         // over 0..range_mm
    int beyond_starts = 40;   // over range_mm..beyond_mm
    double range_mm = 20.0;
    double beyond_mm = 30.0;
    double bin_mm = 2.0;
    double search_deg = 20.0;  // the registration's bounds: +-search_deg, +-search_mm about the identity
    double search_mm = 50.0;
    std::string methods = "siddon";
    std::string measures = "ncc,gc";
    std::string optimizer = optimizer_name(default_optimizer);
    int levels = default_register_levels;
    int max_evaluations = 2000;
    std::string coarse_method = "siddon";  // light field: the coarse stage over the registration bounds
    int coarse_evaluations = 800;
    double photons = 20000.0;
    // The bar the result's similarity must clear (drr_register_params.min_similarity): 1 - margin
    // times the median similarity of calibration registrations started near the truth.
    int calibration_starts = 10;
    double calibration_mm = 2.0;
    double similarity_margin = 0.05;
    unsigned seed = 11;
    std::string csv, svg, markdown, cases;
};

constexpr double success_mm = 2.0, strict_success_mm = 1.0, capture_fraction = 0.95;

// One registration problem: a truth, its radiographs, and where the search starts.
struct Start {
    drr_pose truth, start;
    double initial_mtre = 0;
    std::vector<std::vector<float>> radiographs;
};

drr_pose displaced(const drr_pose &p, const double direction[6], double s) {
    return {p.rx_deg + s * direction[0], p.ry_deg + s * direction[1], p.rz_deg + s * direction[2],
            p.tx_mm + s * direction[3], p.ty_mm + s * direction[4], p.tz_mm + s * direction[5]};
}

bool inside(const drr_pose &p, const drr_search_space &search) {
    const std::array<double, 6> x = pose_values(p);
    for (int k = 0; k < 6; ++k)
        if (x[std::size_t(k)] < search.lo[k] || x[std::size_t(k)] > search.hi[k]) return false;
    return true;
}

// A start `target_mm` of mTRE from `truth`, in a direction drawn uniformly on the 6-D sphere whose
// rotation axes are scaled to mm at `radius_mm` (so that no kind of error is favoured), found by
// bisection along it; redrawn until it lies inside `search`.
drr_pose start_at(const drr_pose &truth, double target_mm, double radius_mm, const std::vector<Point3> &points,
                  const Point3 &isocenter, const drr_search_space &search, std::mt19937_64 &random) {
    const double mm_per_degree = radius_mm * M_PI / 180.0;
    for (int attempt = 0; attempt < 1000; ++attempt) {
        double direction[6], norm = 0.0;
        for (double &d : direction) {
            d = std::normal_distribution<double>(0.0, 1.0)(random);
            norm += d * d;
        }
        for (int k = 0; k < 6; ++k) direction[k] /= std::sqrt(norm) * (k < 3 ? mm_per_degree : 1.0);
        // mTRE grows with s along the direction; bracket the target, then halve.
        double lo = 0.0, hi = std::max(1.0, target_mm);
        while (mtre(displaced(truth, direction, hi), truth, points, isocenter) < target_mm && hi < 1e4) hi *= 2.0;
        for (int i = 0; i < 60; ++i) {
            const double mid = 0.5 * (lo + hi);
            (mtre(displaced(truth, direction, mid), truth, points, isocenter) < target_mm ? lo : hi) = mid;
        }
        const drr_pose start = displaced(truth, direction, 0.5 * (lo + hi));
        if (inside(start, search)) return start;
    }
    throw std::runtime_error(format("no start %.1f mm off lies inside the search space: widen --search-deg, --search-mm",
                                    target_mm));
}

struct Arm {
    std::string method, measure;
};

struct Registration {
    double initial = 0, final = 0, seconds = 0, similarity = 0;
    drr_register_result result{};
};

struct Bin {
    double lo = 0, hi = 0;
    int count = 0, successes = 0, strict_successes = 0;
};

struct Row {
    Arm arm;
    std::vector<Bin> bins;
    double capture_mm = 0;  // the largest initial mTRE up to which every bin succeeds >= 95%
    double success_median = 0, success_p95 = 0, seconds_median = 0, seconds_max = 0;
    int successes = 0, count = 0;
    double min_similarity = 0;            // the bar the registrations were given
    int failures_flagged = 0, successes_flagged = 0;  // results with doubts, among failures / successes
};

std::vector<Bin> make_bins(const Options &o) {
    std::vector<Bin> bins;
    for (double lo = 0.0; lo < o.range_mm - 1e-9; lo += o.bin_mm) bins.push_back({lo, std::min(lo + o.bin_mm, o.range_mm)});
    if (o.beyond_starts > 0 && o.beyond_mm > o.range_mm) bins.push_back({o.range_mm, o.beyond_mm});
    return bins;
}

Row summarise(const Arm &arm, const std::vector<Registration> &runs, const Options &o) {
    Row row{arm, make_bins(o)};
    std::vector<double> finals, seconds;
    for (const Registration &r : runs) {
        seconds.push_back(r.seconds);
        for (Bin &bin : row.bins)
            if (r.initial >= bin.lo && (r.initial < bin.hi || (&bin == &row.bins.back() && r.initial <= bin.hi))) {
                ++bin.count;
                bin.successes += r.final < success_mm;
                bin.strict_successes += r.final < strict_success_mm;
                break;
            }
        if (r.final < success_mm) finals.push_back(r.final);
        (r.final < success_mm ? row.successes_flagged : row.failures_flagged) += r.result.doubts != 0;
    }
    for (const Bin &bin : row.bins) {
        if (bin.count == 0 || double(bin.successes) < capture_fraction * double(bin.count)) break;
        row.capture_mm = bin.hi;
    }
    row.successes = int(finals.size());
    row.count = int(runs.size());
    row.success_median = finals.empty() ? 0.0 : median(finals);
    row.success_p95 = percentile(finals, 0.95);
    row.seconds_median = median(seconds);
    row.seconds_max = *std::max_element(seconds.begin(), seconds.end());
    return row;
}

std::string markdown(const std::vector<Row> &rows, const std::string &heading) {
    std::string text = heading;
    text += "| method | measure | registrations | capture range (95% under 2 mm) | success under 2 mm | under 1 mm | "
            "final mTRE of the successes, median / 95% mm | s per registration (median, max) | min_similarity | "
            "failures doubted | successes doubted |\n"
            "|---|---|---:|---:|---:|---:|---|---|---:|---:|---:|\n";
    for (const Row &r : rows) {
        int strict = 0;
        for (const Bin &b : r.bins) strict += b.strict_successes;
        text += "| " + r.arm.method + " | " + r.arm.measure + " | " + std::to_string(r.count) + " | " +
                format("%.0f mm", r.capture_mm) + " | " + format("%.1f%%", 100.0 * r.successes / r.count) + " | " +
                format("%.1f%%", 100.0 * strict / r.count) + " | " +
                format("%.3f / %.3f", r.success_median, r.success_p95) + " | " +
                format("%.2f, %.2f", r.seconds_median, r.seconds_max) + " | " + format("%.4f", r.min_similarity) +
                " | " + format("%d of %d", r.failures_flagged, r.count - r.successes) + " | " +
                format("%d of %d", r.successes_flagged, r.successes) + " |\n";
    }
    text += "\nSuccess (final mTRE under 2 mm) by initial mTRE, starts per bin in brackets:\n\n| method, measure |";
    std::string rule = "|---|";
    for (const Bin &b : rows.front().bins) {
        text += format(" %.0f-%.0f mm |", b.lo, b.hi);
        rule += "---:|";
    }
    text += "\n" + rule + "\n";
    for (const Row &r : rows) {
        text += "| " + r.arm.method + ", " + r.arm.measure + " |";
        for (const Bin &b : r.bins)
            text += b.count == 0 ? std::string(" - |")
                                 : format(" %.0f%% (%d) |", 100.0 * b.successes / b.count, b.count);
        text += "\n";
    }
    return text;
}

void write_bins_csv(const std::string &path, const std::vector<Row> &rows) {
    std::ofstream out(path);
    out << "method,measure,initial_mtre_lo_mm,initial_mtre_hi_mm,starts,success_2mm,success_1mm,capture_range_mm\n";
    for (const Row &r : rows)
        for (const Bin &b : r.bins)
            out << r.arm.method << ',' << r.arm.measure << ',' << format("%.2f,%.2f", b.lo, b.hi) << ',' << b.count
                << ',' << format("%.4f", b.count ? double(b.successes) / b.count : 0.0) << ','
                << format("%.4f", b.count ? double(b.strict_successes) / b.count : 0.0) << ','
                << format("%.1f", r.capture_mm) << '\n';
    if (!out) throw std::runtime_error(path + ": write failed");
}

void write_plot(const std::string &path, const std::vector<Row> &rows) {
    drr::report::PlotSpec plot;
    plot.title = "Capture range: success (final mTRE < 2 mm) against initial mTRE";
    plot.x_label = "initial mTRE, mm (bin centre)";
    plot.y_label = "success, %";
    plot.log_x = plot.log_y = false;
    for (const Row &r : rows) {
        drr::report::PlotSeries series{r.arm.method + ", " + r.arm.measure, {}, true, true};
        for (const Bin &b : r.bins)
            if (b.count > 0) series.points.push_back({0.5 * (b.lo + b.hi), 100.0 * b.successes / b.count, ""});
        plot.series.push_back(series);
    }
    plot.y_marks.push_back({100.0 * capture_fraction, "95%"});
    drr::report::write_svg_plot(path, plot);
}

int run(const Options &o) {
    if (o.starts < 1 || o.beyond_starts < 0 || !(o.range_mm > 0) || !(o.bin_mm > 0) || !(o.search_deg > 0) ||
        !(o.search_mm > 0))
        throw std::invalid_argument("--starts >= 1, --beyond-starts >= 0, and positive --range-mm, --bin-mm, "
                                    "--search-deg and --search-mm");
    if (!(o.calibration_mm > 0) || !(o.similarity_margin >= 0 && o.similarity_margin < 1))
        throw std::invalid_argument("a positive --calibration-mm and a --similarity-margin in [0, 1)");
    if (o.radiographs != "siddon" && o.radiographs != "plastimatch")
        throw std::invalid_argument("--radiographs must be siddon or plastimatch");
    const Scene scene = o.scene.empty() ? registration_bench_scene() : load_scene(o.scene);
    const int views = int(scene.views.size());
    SlabBuilder builder(scene, scene.threads);
    const std::vector<Point3> points = target_points(builder.ct);
    double radius = 0.0;  // RMS distance of the targets from the isocentre
    for (const Point3 &p : points)
        for (int a = 0; a < 3; ++a) radius += (p[a] - builder.isocenter[a]) * (p[a] - builder.isocenter[a]);
    radius = std::sqrt(radius / double(points.size()));
    drr_search_space search;
    for (int k = 0; k < 6; ++k) {
        search.lo[k] = k < 3 ? -o.search_deg : -o.search_mm;
        search.hi[k] = -search.lo[k];
    }

    // Truths, radiographs and starts: the same for every method and measure. Starts k = 0..n-1
    // over [lo, hi) of initial mTRE lie one in each of n equal slices, at a random place in it.
    Session truth_session(register_config(scene, DRR_METHOD_SIDDON, 0));
    truth_session.set_volume(builder.ct.volume, builder.isocenter.data());
    for (int v = 0; v < views; ++v) truth_session.set_view(v, scene.views[std::size_t(v)]);
    std::unique_ptr<drr::bench::PeerRenderer> peer;
    if (o.radiographs == "plastimatch") {
        if (!drr::bench::plastimatch_available())
            throw std::runtime_error("--radiographs plastimatch: no plastimatch on PATH (apt-get install plastimatch)");
        const std::string work = o.work_dir.empty()
                                     ? std::filesystem::temp_directory_path().string() + "/drr-capture-range-peer"
                                     : o.work_dir;
        peer = std::make_unique<drr::bench::PeerRenderer>(builder.ct, builder.isocenter, scene.views, work,
                                                          scene.threads);
    }
    // The truth's line integrals in every view, by the renderer of the radiographs.
    const auto truth_images = [&](const drr_pose &truth) {
        if (peer) return peer->render(truth);
        std::vector<std::vector<float>> images(static_cast<std::size_t>(views));
        for (int v = 0; v < views; ++v) truth_session.render(v, DRR_METHOD_SIDDON, truth, images[std::size_t(v)]);
        return images;
    };
    const auto draw_starts = [&](int n, double lo, double hi, std::mt19937_64 &random, std::vector<Start> *out,
                                 Progress *progress) {
        for (int k = 0; k < n; ++k) {
            Start s;
            double x[6];
            for (int a = 0; a < 6; ++a)
                x[a] = std::uniform_real_distribution<double>(scene.search.lo[a], scene.search.hi[a])(random);
            s.truth = drr_pose{x[0], x[1], x[2], x[3], x[4], x[5]};
            const double target = lo + (hi - lo) * (k + std::uniform_real_distribution<double>(0.0, 1.0)(random)) / n;
            s.start = start_at(s.truth, target, radius, points, builder.isocenter, search, random);
            s.initial_mtre = mtre(s.start, s.truth, points, builder.isocenter);
            const std::vector<std::vector<float>> images = truth_images(s.truth);
            for (int v = 0; v < views; ++v) {
                const drr_view &view = scene.views[std::size_t(v)];
                s.radiographs.push_back(
                    simulate_radiograph(images[std::size_t(v)], view.cols, view.rows, o.photons, random));
            }
            out->push_back(std::move(s));
            if (progress) progress->advance(1);
        }
    };
    std::vector<Start> starts, calibration;
    {
        std::mt19937_64 random(o.seed);
        Progress progress("truths and starts", std::uint64_t(o.starts + o.beyond_starts), "starts");
        draw_starts(o.starts, 0.0, o.range_mm, random, &starts, &progress);
        draw_starts(o.beyond_starts, o.range_mm, o.beyond_mm, random, &starts, &progress);
        progress.finish();
        // Calibration starts of their own (another seed), near the truth: what a commissioning
        // run on the controller's own images would register.
        std::mt19937_64 calibration_random(o.seed + 1000003u);
        draw_starts(o.calibration_starts, 0.0, o.calibration_mm, calibration_random, &calibration, nullptr);
    }

    std::ofstream cases;
    if (!o.cases.empty()) {
        cases.open(o.cases);
        cases << "method,measure,start,initial_mtre_mm,final_mtre_mm,seconds,evaluations,coarse_evaluations,"
                 "stage_evaluations,outcome,doubts,"
                 "similarity,at_bound,weak,weakest_firmness,truth_rx,truth_ry,truth_rz,truth_tx,truth_ty,truth_tz,"
                 "start_rx,start_ry,start_rz,start_tx,start_ty,start_tz,found_rx,found_ry,found_rz,found_tx,found_ty,"
                 "found_tz\n";
    }
    std::vector<Row> rows;
    for (const std::string &method_text : split_list(o.methods)) {
        const int32_t method = method_from_name(method_text);
        std::vector<SlabBlob> slabs;
        if (method == DRR_METHOD_LIGHTFIELD) slabs = build_scene_slabs(builder);
        // A light-field arm searches inside its slabs' space (the scene's search space), after a
        // ray-cast coarse stage over the registration bounds that finds it from far off.
        const bool staged = method == DRR_METHOD_LIGHTFIELD && o.coarse_method != "none";
        const int32_t coarse_method = staged ? method_from_name(o.coarse_method) : 0;
        drr_config config = register_config(scene, method, 0);
        if (staged) config.features |= feature_of_method(coarse_method);
        Session session(config);
        session.set_volume(builder.ct.volume, builder.isocenter.data());
        for (int v = 0; v < views; ++v) {
            session.set_view(v, scene.views[std::size_t(v)]);
            session.set_view_output(v, scene_output(scene, std::size_t(v)));
        }
        for (int v = 0; v < int(slabs.size()); ++v)
            check(drr_attach_slab(session.context(), v, slabs[std::size_t(v)].data(), slabs[std::size_t(v)].size()),
                  "drr_attach_slab");
        for (const std::string &measure_text : split_list(o.measures)) {
            const Arm arm{staged ? method_text + " after " + o.coarse_method : method_text, measure_text};
            drr_register_params params =
                scene_register_params(scene, measure_from_name(measure_text), method, views, o.max_evaluations);
            params.search = method == DRR_METHOD_LIGHTFIELD ? scene.search : search;
            if (staged) {
                params.coarse_method = coarse_method;
                params.coarse_search = search;
                params.coarse_max_evaluations = o.coarse_evaluations;
            }
            params.optimizer = optimizer_from_name(o.optimizer);
            params.levels = o.levels;
            params.clock = &steady_seconds;
            // The bar: 1 - margin times the median similarity the calibration registrations reach.
            if (!calibration.empty()) {
                std::vector<double> reached;
                for (const Start &s : calibration) {
                    std::vector<const float *> pointers;
                    for (const auto &r : s.radiographs) pointers.push_back(r.data());
                    drr_register_result result;
                    check(drr_register(session.context(), pointers.data(), &params, &s.start, &result), "drr_register");
                    if (result.outcome == DRR_REGISTER_CONVERGED) reached.push_back(result.similarity);
                }
                if (reached.empty()) throw std::runtime_error("no calibration registration converged: no bar to set");
                params.min_similarity = (1.0 - o.similarity_margin) * median(reached);
            }
            std::vector<Registration> runs;
            Progress progress(method_text + ", " + measure_text, starts.size(), "registrations");
            for (std::size_t i = 0; i < starts.size(); ++i) {
                const Start &s = starts[i];
                std::vector<const float *> pointers;
                for (const auto &r : s.radiographs) pointers.push_back(r.data());
                Registration run;
                const auto began = Clock::now();
                check(drr_register(session.context(), pointers.data(), &params, &s.start, &run.result), "drr_register");
                run.seconds = std::chrono::duration<double>(Clock::now() - began).count();
                run.initial = s.initial_mtre;
                run.final = mtre(run.result.pose, s.truth, points, builder.isocenter);
                runs.push_back(run);
                if (cases.is_open()) {
                    const drr_register_result &r = run.result;
                    cases << arm.method << ',' << measure_text << ',' << i << ','
                          << format("%.4f,%.4f,%.4f", run.initial, run.final, run.seconds) << ',' << r.evaluations
                          << ',' << r.coarse_evaluations << ',' << r.stage_evaluations << ',' << r.outcome << ',' << r.doubts << ','
                          << format("%.6f", r.similarity) << ',' << r.at_bound << ',' << r.weak << ','
                          << format("%.6g", r.weakest_firmness);
                    for (const drr_pose &p : {s.truth, s.start, r.pose})
                        for (double x : pose_values(p)) cases << ',' << format("%.4f", x);
                    cases << '\n';
                }
                progress.advance(1);
            }
            progress.finish();
            rows.push_back(summarise(arm, runs, o));
            rows.back().min_similarity = params.min_similarity;
        }
    }
    if (cases.is_open() && !cases) throw std::runtime_error(o.cases + ": write failed");
    const std::string heading =
        "### Capture range\n\n" + builder.ct.description +
        (peer ? std::string(", radiographs rendered by Plastimatch (drr -i exact) of the CT it moved to the truth "
                            "(convert --xf, linear)")
              : std::string(", radiographs rendered by this library's Siddon")) +
        format(", %d views; truths uniform in the scene's search "
                                                               "space (+-%.0f deg, +-%.0f mm); ",
                                                               views, scene.search.hi[0], scene.search.hi[3]) +
        format("%d starts over initial mTRE 0-%.0f mm and %d over %.0f-%.0f mm, each in a random direction of the "
               "6-D pose space; ",
               o.starts, o.range_mm, o.beyond_starts, o.range_mm, o.beyond_mm) +
        format("registration bounds +-%.0f deg, +-%.0f mm; %s, %d levels, at most %d evaluations; ", o.search_deg,
               o.search_mm, o.optimizer.c_str(), o.levels, o.max_evaluations) +
        format("light field inside the scene's search space after a %s stage of at most %d evaluations over the "
               "registration bounds; ",
               o.coarse_method.c_str(), o.coarse_evaluations) +
        (o.calibration_starts > 0
             ? format("min_similarity %.2f times the median similarity of %d registrations started within %.1f mm "
                      "(their own truths and noise); ",
                      1.0 - o.similarity_margin, o.calibration_starts, o.calibration_mm)
             : std::string("no min_similarity; ")) +
        format("%.0f photons per unattenuated pixel; %d threads; ", o.photons, scene.threads) +
        drr::bench::describe_machine() + "\n\n";
    const std::string table = markdown(rows, heading);
    std::fputs(table.c_str(), stdout);
    if (!o.markdown.empty()) std::ofstream(o.markdown) << table;
    if (!o.csv.empty()) write_bins_csv(o.csv, rows);
    if (!o.svg.empty()) write_plot(o.svg, rows);
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    Options o;
    CLI::App app{
        "drr-capture-range: success of registration against its initial error (van de Kraats et al. 2005). "
        "Radiographs simulated from truths in the scene's search space; starts at initial mTRE spread evenly "
        "over 0..--range-mm and --range-mm..--beyond-mm in random directions; success at final mTRE < 2 mm."};
    app.add_option("--scene", o.scene, "scene file (default: two 256^2 views at +-45 degrees of the torso phantom)")
        ->check(CLI::ExistingFile);
    app.add_option("--radiographs", o.radiographs,
                   "who renders the truth's radiographs: siddon (this library) or plastimatch (its drr of the CT "
                   "moved by its convert --xf)")
        ->capture_default_str();
    app.add_option("--work-dir", o.work_dir, "folder for Plastimatch's files (default: in the temporary folder)");
    app.add_option("--starts", o.starts, "starts over initial mTRE 0..--range-mm")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));
    app.add_option("--beyond-starts", o.beyond_starts, "starts over --range-mm..--beyond-mm")
        ->capture_default_str()
        ->check(CLI::Range(0, 100000));
    app.add_option("--range-mm", o.range_mm, "initial mTRE range of the binned starts, mm")->capture_default_str();
    app.add_option("--beyond-mm", o.beyond_mm, "upper end of the bin beyond, mm")->capture_default_str();
    app.add_option("--bin-mm", o.bin_mm, "width of the initial-mTRE bins, mm")->capture_default_str();
    app.add_option("--search-deg", o.search_deg, "registration bounds on rotations, +- degrees")->capture_default_str();
    app.add_option("--search-mm", o.search_mm, "registration bounds on translations, +- mm")->capture_default_str();
    app.add_option("--methods", o.methods, "siddon, trilinear, lightfield")->capture_default_str();
    app.add_option("--measures", o.measures, "ncc, gc, mi")->capture_default_str();
    app.add_option("--optimizer", o.optimizer, "best-neighbour or nelder-mead")->capture_default_str();
    app.add_option("--levels", o.levels, "resolution levels, coarse to fine")
        ->capture_default_str()
        ->check(CLI::Range(1, DRR_MAX_REGISTER_LEVELS));
    app.add_option("--max-evaluations", o.max_evaluations, "most poses per registration")
        ->capture_default_str()
        ->check(CLI::Range(2, 100000000));
    app.add_option("--coarse-method", o.coarse_method,
                   "light field: the coarse stage's ray caster over the registration bounds, siddon, trilinear or "
                   "none (then the light field searches the scene's search space from the start clamped into it)")
        ->capture_default_str();
    app.add_option("--coarse-evaluations", o.coarse_evaluations, "light field: the coarse stage's budget")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000000));
    app.add_option("--calibration-starts", o.calibration_starts,
                   "registrations started within --calibration-mm of the truth that set min_similarity (0: none)")
        ->capture_default_str()
        ->check(CLI::Range(0, 100000));
    app.add_option("--calibration-mm", o.calibration_mm, "initial mTRE of the calibration starts, mm")
        ->capture_default_str();
    app.add_option("--similarity-margin", o.similarity_margin,
                   "min_similarity is (1 - margin) times the calibration's median similarity")
        ->capture_default_str();
    app.add_option("--photons", o.photons, "photons per unattenuated pixel")->capture_default_str();
    app.add_option("--seed", o.seed, "random seed of truths, starts and noise")->capture_default_str();
    app.add_option("--csv", o.csv, "write the bins of every arm as CSV");
    app.add_option("--cases", o.cases, "write every registration as CSV");
    app.add_option("--svg", o.svg, "write success against initial mTRE as SVG");
    app.add_option("--markdown", o.markdown, "write the Markdown report");
    return drr::tools::parse_and_run(app, argc, argv, "drr-capture-range", [&] { return run(o); });
}
