// SPDX-License-Identifier: Apache-2.0
// drr-register-bench: the accuracy of registration against its run time. Trials with ground-truth
// poses drawn from the search space; radiographs simulated from the truth with Siddon and made
// realistic (exponential attenuation to intensity, a smooth gain field and scatter, Poisson
// noise, and a detector's own log scale; with --polychromatic a beam of four energies hardening in
// soft tissue and bone); registration from the identity pose with each method and measure (and
// with --corrections, without and with the DRRs mapped by a water step wedge's correction). Reports success rate (mTRE
// < 1 mm), mTRE median and 95th percentile, per-axis errors, time and evaluations, as a Markdown table (stdout), a CSV
// and an SVG plot.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <memory>
#include <random>

#include <CLI/CLI.hpp>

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
    int trials = 50;
    int raycast_trials = 10;
    std::string methods = "lightfield,siddon";
    std::string measures = "ncc,gc,mi";
    std::string raycast_measures = "ncc";
    std::string optimizers = "best-neighbour,nelder-mead";
    std::string levels = "1,3";
    std::string raycast_optimizers = optimizer_name(default_optimizer);
    std::string raycast_levels = std::to_string(default_register_levels);
    int one_view_trials = 20;
    std::string one_view_measures = "ncc";
    int max_evaluations = 1000;
    double photons = 20000.0;
    bool polychromatic = false;
    std::string corrections = "none";
    unsigned seed = 7;
    std::string csv, svg, markdown, cases;
};

// A polychromatic beam: four energy bins of a filtered 120 kV spectrum (fluence weights w), each
// attenuated relative to the effective energy the CT's mu holds for (60 keV) as water is
// (40, 60, 80, 110 keV: 1.303, 1, 0.892, 0.80 times) and as cortical bone is (2.11, 1, 0.708,
// 0.54: bone's photoelectric share falls faster with energy). A ray with line integrals p_soft
// through soft tissue and p_bone through bone (of the CT's mu) is measured as
// -ln sum w exp(-r p_soft - q p_bone): below p_soft + p_bone where rays are long (beam
// hardening), and by more where they cross bone. A water step wedge's correction fixes the first
// and not the second.
constexpr double beam_weight[4] = {0.2, 0.35, 0.3, 0.15};
constexpr double water_ratio[4] = {1.303, 1.0, 0.892, 0.80};
constexpr double bone_ratio[4] = {2.11, 1.0, 0.708, 0.54};

double polychromatic_log(double p_soft, double p_bone = 0.0) {
    double sum = 0.0;
    for (int e = 0; e < 4; ++e) sum += beam_weight[e] * std::exp(-water_ratio[e] * p_soft - bone_ratio[e] * p_bone);
    return -std::log(sum);
}

// The CT's mu split at 100 HU (the linear formula with the library's mu of water): soft tissue's
// share of every voxel, and bone's (what lies above 100 HU's mu). Their sum is the linear formula.
const drr_calibration_point soft_share[2] = {{-1000.0, 0.0}, {100.0, 0.022}};
const drr_calibration_point bone_share[2] = {{100.0, 0.0}, {32767.0, 0.02 * (1.0 + 32.767) - 0.022}};

// The beam-hardening correction a clinic measures: a water step wedge of line integrals 0..p_max
// in 0.25 steps, its measured log signal fitted by least squares with c1 p + c2 p^2 + c3 p^3 (the
// view output's polynomial, no constant term). Returns c1..c3 and the fit's largest error.
std::array<double, 4> fit_correction(double p_max) {
    double m[3][4] = {};  // normal equations, augmented
    for (double p = 0.25; p <= p_max + 1e-9; p += 0.25) {
        const double basis[3] = {p, p * p, p * p * p}, y = polychromatic_log(p);
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) m[r][c] += basis[r] * basis[c];
            m[r][3] += basis[r] * y;
        }
    }
    for (int k = 0; k < 3; ++k)  // Gauss-Jordan on a positive definite 3 x 3
        for (int r = 0; r < 3; ++r) {
            if (r == k) continue;
            const double f = m[r][k] / m[k][k];
            for (int c = k; c < 4; ++c) m[r][c] -= f * m[k][c];
        }
    std::array<double, 4> out{m[0][3] / m[0][0], m[1][3] / m[1][1], m[2][3] / m[2][2], 0.0};
    for (double p = 0.0; p <= p_max + 1e-9; p += 0.01)
        out[3] = std::max(out[3], std::abs(out[0] * p + out[1] * p * p + out[2] * p * p * p - polychromatic_log(p)));
    return out;
}

drr_view_output correction_output(const std::array<double, 4> &fit) {
    drr_view_output o = line_integral_output();
    o.mapping = DRR_MAPPING_POLYNOMIAL;
    o.count = 3;
    for (int k = 0; k < 3; ++k) o.coefficients[k] = fit[std::size_t(k)];
    return o;
}

struct Trial {
    drr_pose truth;
    std::vector<std::vector<float>> radiographs;
};

// One arm of the benchmark: how it registers.
struct Arm {
    std::string method, measure, optimizer;
    int levels = 1;
    int views = 2;  // views 0 .. views-1 of the scene
    int trials = 0;
    std::string beam = "mono";  // the radiographs' beam, and with "poly": "none" or "polynomial" correction
    bool corrected = false;     // the DRRs mapped by the fitted beam-hardening polynomial
};

std::string beam_label(const Arm &arm) {
    return arm.beam == "mono" ? "mono" : arm.corrected ? "poly, corrected" : "poly, uncorrected";
}

struct Row {
    Arm arm;
    double success = 0, mtre_median = 0, mtre_p95 = 0;
    double axis_median[6] = {};
    double seconds_median = 0, seconds_max = 0, evaluations_median = 0, coarse_evaluations_median = 0;
    double weak_rate = 0;  // trials whose result named a weakly constrained parameter
};

std::string arm_name(const Arm &arm) {
    return arm.method + ", " + arm.measure + ", " + arm.optimizer + ", " + std::to_string(arm.levels) +
           (arm.levels == 1 ? " level" : " levels") + (arm.views == 1 ? ", one view" : "") +
           (arm.beam == "mono" ? "" : ", " + beam_label(arm));
}

// Registers every trial of one arm from the identity pose; one line per trial to `log` if given.
Row run_arm(const Arm &arm, const Scene &scene, Session &session, const std::vector<Trial> &cases,
            const std::vector<Point3> &points, const std::array<double, 3> &isocenter,
            int max_evaluations, const drr_view_output &correction, std::ofstream *log) {
    // A polychromatic arm's DRRs: with or without the correction; else the scene's own outputs.
    for (int v = 0; v < int(scene.views.size()); ++v)
        session.set_view_output(v, arm.corrected        ? correction
                                   : arm.beam == "poly" ? line_integral_output()
                                                        : scene_output(scene, std::size_t(v)));
    const int32_t measure = measure_from_name(arm.measure), method = method_from_name(arm.method);
    drr_register_params params = scene_register_params(scene, measure, method, arm.views, max_evaluations);
    params.clock = &steady_seconds;
    params.optimizer = optimizer_from_name(arm.optimizer);
    params.levels = arm.levels;
    std::vector<double> errors, seconds, evaluations, coarse, axis[6];
    int successes = 0, weak = 0;
    Progress progress(arm_name(arm), std::uint64_t(arm.trials), "registrations");
    for (int t = 0; t < arm.trials; ++t) {
        const Trial &trial = cases[std::size_t(t)];
        std::vector<const float *> pointers;
        for (const auto &r : trial.radiographs) pointers.push_back(r.data());
        const drr_pose start{0, 0, 0, 0, 0, 0};
        drr_register_result result;
        const auto began = Clock::now();
        check(drr_register(session.context(), pointers.data(), &params, &start, &result), "drr_register");
        seconds.push_back(std::chrono::duration<double>(Clock::now() - began).count());
        const double e = mtre(result.pose, trial.truth, points, isocenter);
        errors.push_back(e);
        successes += e < 1.0;
        weak += result.weak != 0;
        evaluations.push_back(result.evaluations);
        coarse.push_back(result.coarse_evaluations);
        const std::array<double, 6> found = pose_values(result.pose), truth = pose_values(trial.truth);
        for (int k = 0; k < 6; ++k) axis[k].push_back(std::abs(found[k] - truth[k]));
        if (log != nullptr) {
            *log << arm.method << ',' << arm.measure << ',' << arm.optimizer << ',' << arm.levels << ',' << arm.views
                 << ',' << t;
            for (double x : truth) *log << ',' << format("%.4f", x);
            for (double x : found) *log << ',' << format("%.4f", x);
            *log << ',' << format("%.4f,%.4f", e, seconds.back()) << ',' << result.evaluations << ','
                 << result.coarse_evaluations << ',' << result.outcome << ',' << result.weak << ',' << beam_label(arm)
                 << '\n';
        }
        progress.advance(1);
    }
    progress.finish();
    Row row{arm};
    row.success = double(successes) / arm.trials;
    row.weak_rate = double(weak) / arm.trials;
    row.mtre_median = median(errors);
    row.mtre_p95 = percentile(errors, 0.95);
    for (int k = 0; k < 6; ++k) row.axis_median[k] = median(axis[k]);
    row.seconds_median = median(seconds);
    row.seconds_max = *std::max_element(seconds.begin(), seconds.end());
    row.evaluations_median = median(evaluations);
    row.coarse_evaluations_median = median(coarse);
    return row;
}

std::string markdown_table(const std::vector<Row> &rows) {
    std::string table =
        "| method | measure | optimizer | levels | views | trials | success (mTRE < 1 mm) | mTRE median mm | mTRE 95% "
        "mm "
        "| median error rx, ry, rz deg | median error tx, ty, tz mm | s per registration (median, max) | evaluations "
        "(median; of which binned) | weak named | beam "
        "|\n|---|---|---|---:|---:|---:|---:|---:|---:|---|---|---|---|---:|---|"
        "\n";
    for (const Row &r : rows)
        table += "| " + r.arm.method + " | " + r.arm.measure + " | " + r.arm.optimizer + " | " +
                 std::to_string(r.arm.levels) + " | " + std::to_string(r.arm.views) + " | " +
                 std::to_string(r.arm.trials) + " | " + format("%.0f%%", 100.0 * r.success) + " | " +
                 format("%.3f", r.mtre_median) + " | " + format("%.3f", r.mtre_p95) + " | " +
                 format("%.3f, %.3f, %.3f", r.axis_median[0], r.axis_median[1], r.axis_median[2]) + " | " +
                 format("%.3f, %.3f, %.3f", r.axis_median[3], r.axis_median[4], r.axis_median[5]) + " | " +
                 format("%.3f, %.3f", r.seconds_median, r.seconds_max) + " | " +
                 format("%.0f; %.0f", r.evaluations_median, r.coarse_evaluations_median) + " | " +
                 format("%.0f%%", 100.0 * r.weak_rate) + " | " + beam_label(r.arm) + " |\n";
    return table;
}

void write_csv(const std::string &path, const std::vector<Row> &rows) {
    std::ofstream out(path);
    out << "method,measure,optimizer,levels,views,trials,success,mtre_median_mm,mtre_p95_mm,rx_deg,ry_deg,rz_deg,"
           "tx_mm,ty_mm,tz_mm,seconds_median,seconds_max,evaluations_median,coarse_evaluations_median,weak_rate,beam\n";
    for (const Row &r : rows) {
        out << r.arm.method << ',' << r.arm.measure << ',' << r.arm.optimizer << ',' << r.arm.levels << ','
            << r.arm.views << ',' << r.arm.trials << ',' << format("%.4f", r.success) << ','
            << format("%.5f,%.5f", r.mtre_median, r.mtre_p95);
        for (double e : r.axis_median) out << ',' << format("%.5f", e);
        out << ','
            << format("%.5f,%.5f,%.1f,%.1f", r.seconds_median, r.seconds_max, r.evaluations_median,
                      r.coarse_evaluations_median)
            << ',' << format("%.4f", r.weak_rate) << ",\"" << beam_label(r.arm) << "\"\n";
    }
    if (!out) throw std::runtime_error(path + ": write failed");
}

// One curve per method, measure, optimizer and view count, through its level counts in the order
// run (1, 2, 3: coarse to fine shortens the time), each point labelled with its levels.
void write_plot(const std::string &path, const std::vector<Row> &rows) {
    drr::report::PlotSpec plot;
    plot.title = "Registration: median mTRE against median time per registration";
    plot.x_label = "s per registration (log)";
    plot.y_label = "median mTRE, mm (log)";
    for (const Row &r : rows) {
        const std::string name = r.arm.method + ", " + r.arm.measure + ", " + r.arm.optimizer +
                                 (r.arm.views == 1 ? ", one view" : "") +
                                 (r.arm.beam == "mono" ? "" : ", " + beam_label(r.arm));
        auto series = std::find_if(plot.series.begin(), plot.series.end(),
                                   [&name](const drr::report::PlotSeries &s) { return s.name == name; });
        if (series == plot.series.end()) {
            plot.series.push_back({name, {}, true, false});
            series = plot.series.end() - 1;
        }
        series->points.push_back({r.seconds_median, r.mtre_median, format("L%d", r.arm.levels)});
    }
    plot.y_marks.push_back({0.5, "0.5 mm target"});
    plot.x_marks.push_back({0.5, "0.5 s target"});
    drr::report::write_svg_plot(path, plot);
}

int run(const Options &o) {
    const Scene scene = o.scene.empty() ? registration_bench_scene() : load_scene(o.scene);
    const int views = int(scene.views.size());
    SlabBuilder builder(scene, scene.threads);
    const std::vector<Point3> points = target_points(builder.ct);

    // Ground truth and radiographs, the same for every method and measure.
    std::mt19937_64 random(o.seed);
    const int trials = std::max({o.trials, o.raycast_trials, o.one_view_trials});
    std::vector<Trial> cases(static_cast<std::size_t>(trials));
    std::vector<bool> corrections;
    for (const std::string &c : split_list(o.corrections)) {
        if (c != "none" && c != "polynomial")
            throw std::invalid_argument("--corrections: none or polynomial, not " + c);
        if (c == "polynomial" && !o.polychromatic)
            throw std::invalid_argument("--corrections polynomial corrects a polychromatic beam: add --polychromatic");
        corrections.push_back(c == "polynomial");
    }
    double longest = 0.0;  // line integral of the truth DRRs: the step wedge reaches beyond it
    std::vector<std::array<double, 2>> beam_pixels;  // polychromatic: each truth pixel's p and measured log
    {
        drr_config truth_config = register_config(scene, DRR_METHOD_SIDDON, 0);
        truth_config.calibration = o.polychromatic ? 1 : 0;
        Session truth_session(truth_config);
        std::unique_ptr<Session> bone_session;
        if (o.polychromatic) {
            // Soft tissue's and bone's line integrals, each through its share of the linear formula's
            // mu: a CT of int16 HU read by that formula with the library's mu of water.
            const drr_volume &ct = builder.ct.volume;
            if (ct.voxel_type != DRR_VOXEL_I16_HU || ct.calibration != nullptr || ct.mu_water_per_mm != 0.0)
                throw std::invalid_argument(
                    "--polychromatic splits the linear formula's mu of an int16 HU CT: a "
                    "float CT, a calibration curve or another mu of water is not supported");
            drr_volume soft = ct, bone = ct;
            soft.calibration = soft_share;
            bone.calibration = bone_share;
            soft.calibration_points = bone.calibration_points = 2;
            soft.air_threshold_hu = bone.air_threshold_hu = -1000.0;  // the whole volume in both
            truth_session.set_volume(soft, builder.isocenter.data());
            bone_session = std::make_unique<Session>(truth_config);
            bone_session->set_volume(bone, builder.isocenter.data());
            for (int v = 0; v < views; ++v) bone_session->set_view(v, scene.views[std::size_t(v)]);
        } else {
            truth_session.set_volume(builder.ct.volume, builder.isocenter.data());
        }
        for (int v = 0; v < views; ++v) truth_session.set_view(v, scene.views[std::size_t(v)]);
        for (Trial &t : cases) {
            double x[6];
            for (int k = 0; k < 6; ++k)
                x[k] = std::uniform_real_distribution<double>(scene.search.lo[k], scene.search.hi[k])(random);
            t.truth = drr_pose{x[0], x[1], x[2], x[3], x[4], x[5]};
            for (int v = 0; v < views; ++v) {
                std::vector<float> p, p_bone;
                truth_session.render(v, DRR_METHOD_SIDDON, t.truth, p);
                if (o.polychromatic) bone_session->render(v, DRR_METHOD_SIDDON, t.truth, p_bone);
                for (std::size_t k = 0; k < p.size(); ++k) {
                    const double total = double(p[k]) + (o.polychromatic ? double(p_bone[k]) : 0.0);
                    longest = std::max(longest, total);
                    if (!o.polychromatic) continue;
                    p[k] = float(polychromatic_log(double(p[k]), double(p_bone[k])));
                    beam_pixels.push_back({total, double(p[k])});
                }
                const drr_view &view = scene.views[std::size_t(v)];
                t.radiographs.push_back(simulate_radiograph(p, view.cols, view.rows, o.photons, random));
            }
        }
    }

    // The wedge up to a whole unit beyond the longest ray.
    const std::array<double, 4> fit = fit_correction(std::ceil(longest) + 1.0);
    const drr_view_output correction = correction_output(fit);
    // How far the DRRs are from the noise-free polychromatic signal, without and with the
    // correction: largest and RMS over the pixels on the body (p > 0.05).
    double worst[2] = {0, 0}, squares[2] = {0, 0};
    std::size_t body = 0;
    for (const auto &[p, measured] : beam_pixels) {
        if (p <= 0.05) continue;
        ++body;
        const double error[2] = {p - measured, fit[0] * p + fit[1] * p * p + fit[2] * p * p * p - measured};
        for (int c = 0; c < 2; ++c) {
            worst[c] = std::max(worst[c], std::abs(error[c]));
            squares[c] += error[c] * error[c];
        }
    }
    const double rms[2] = {body ? std::sqrt(squares[0] / double(body)) : 0.0,
                           body ? std::sqrt(squares[1] / double(body)) : 0.0};
    std::vector<Row> rows;
    std::ofstream cases_log;
    if (!o.cases.empty()) {
        cases_log.open(o.cases);
        cases_log
            << "method,measure,optimizer,levels,views,trial,truth_rx,truth_ry,truth_rz,truth_tx,truth_ty,truth_tz,"
               "found_rx,found_ry,found_rz,found_tx,found_ty,found_tz,mtre_mm,seconds,evaluations,"
               "coarse_evaluations,outcome,weak,beam\n";
    }
    for (const std::string &method_text : split_list(o.methods)) {
        const int32_t method = method_from_name(method_text);
        const bool raycast = method != DRR_METHOD_LIGHTFIELD;
        // Light field: the scene's slabs, built here in memory.
        std::vector<SlabBlob> slabs;
        if (!raycast) slabs = build_scene_slabs(builder);
        Session session(register_config(scene, method, 0));
        session.set_volume(builder.ct.volume, builder.isocenter.data());
        for (int v = 0; v < views; ++v) session.set_view(v, scene.views[std::size_t(v)]);
        for (int v = 0; v < int(slabs.size()); ++v)
            check(drr_attach_slab(session.context(), v, slabs[std::size_t(v)].data(), slabs[std::size_t(v)].size()),
                  "drr_attach_slab");
        std::vector<Arm> arms;
        const std::string beam = o.polychromatic ? "poly" : "mono";
        for (const std::string &measure : split_list(raycast ? o.raycast_measures : o.measures))
            for (const std::string &optimizer : split_list(raycast ? o.raycast_optimizers : o.optimizers))
                for (const int levels : parse_int_list(raycast ? o.raycast_levels : o.levels, "--levels"))
                    for (const bool corrected : corrections)
                        arms.push_back({method_text, measure, optimizer, levels, views,
                                        raycast ? o.raycast_trials : o.trials, beam, corrected});
        // One view alone: the depth along its beam is weakly constrained, and should be named so.
        if (!raycast && o.one_view_trials > 0 && views > 1)
            for (const std::string &measure : split_list(o.one_view_measures))
                for (const bool corrected : corrections)
                    arms.push_back({method_text, measure, optimizer_name(default_optimizer), default_register_levels, 1,
                                    o.one_view_trials, beam, corrected});
        for (const Arm &arm : arms)
            if (arm.trials > 0)
                rows.push_back(run_arm(arm, scene, session, cases, points, builder.isocenter, o.max_evaluations,
                                       correction, o.cases.empty() ? nullptr : &cases_log));
        for (int v = 0; v < int(slabs.size()); ++v) check(drr_detach_slab(session.context(), v), "drr_detach_slab");
    }
    if (!o.cases.empty() && !cases_log) throw std::runtime_error(o.cases + ": write failed");
    const std::string table =
        "### Registration: accuracy against run time\n\n" +
        format(
            "%s, %d views, %.0f photons per unattenuated pixel, start at the identity pose, %d threads, at most %d "
            "evaluations; ",
            builder.ct.description.c_str(), views, o.photons, scene.threads, o.max_evaluations) +
        drr::bench::describe_machine() + "\n\n" +
        (o.polychromatic
             ? format("Polychromatic beam (4 energy bins, soft tissue and bone hardening apart; longest ray %.2f): "
                      "correction from a water step wedge to %.0f, %.5f p %+.6f p^2 %+.7f p^3, ",
                      longest, std::ceil(longest) + 1.0, fit[0], fit[1], fit[2]) +
                   format("largest fit error %.2g. DRR minus the noise-free polychromatic signal on the body, "
                          "largest and RMS: uncorrected %.3f and %.4f, corrected %.3f and %.4f.\n\n",
                          fit[3], worst[0], rms[0], worst[1], rms[1])
             : std::string()) +
        markdown_table(rows);
    std::fputs(table.c_str(), stdout);
    if (!o.markdown.empty()) std::ofstream(o.markdown) << table;
    if (!o.csv.empty()) write_csv(o.csv, rows);
    if (!o.svg.empty()) write_plot(o.svg, rows);
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    Options o;
    CLI::App app{
        "drr-register-bench: registration accuracy (mTRE against ground truth) and run time on simulated "
        "radiographs, per method and measure."};
    app.add_option("--scene", o.scene, "scene file (default: two 256^2 views at +-45 degrees of the torso phantom)")
        ->check(CLI::ExistingFile);
    app.add_option("--trials", o.trials, "trials per light-field measure")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));
    app.add_option("--raycast-trials", o.raycast_trials, "trials per ray-cast measure (slower)")
        ->capture_default_str()
        ->check(CLI::Range(0, 100000));
    app.add_option("--methods", o.methods, "lightfield, siddon, trilinear")->capture_default_str();
    app.add_option("--measures", o.measures, "measures with the light field: ncc, gc, mi")->capture_default_str();
    app.add_option("--raycast-measures", o.raycast_measures, "measures with ray casting")->capture_default_str();
    app.add_option("--optimizers", o.optimizers, "with the light field: best-neighbour, nelder-mead")
        ->capture_default_str();
    app.add_option("--levels", o.levels, "with the light field: resolution levels to try, each 1..3 (coarse to fine)")
        ->capture_default_str();
    app.add_option("--raycast-optimizers", o.raycast_optimizers, "with ray casting")->capture_default_str();
    app.add_option("--raycast-levels", o.raycast_levels, "with ray casting")->capture_default_str();
    app.add_option("--one-view-trials", o.one_view_trials,
                   "trials registering view 0 alone (light field, the default optimizer and levels)")
        ->capture_default_str()
        ->check(CLI::Range(0, 100000));
    app.add_option("--one-view-measures", o.one_view_measures, "measures of the one-view arm")->capture_default_str();
    app.add_option("--max-evaluations", o.max_evaluations, "per registration")->capture_default_str();
    app.add_option("--photons", o.photons, "photons per unattenuated pixel (Poisson noise)")->capture_default_str();
    app.add_flag("--polychromatic", o.polychromatic,
                 "simulate the radiographs with a polychromatic beam (beam hardening in water-like tissue)");
    app.add_option("--corrections", o.corrections,
                   "none, polynomial: register without and with the fitted beam-hardening correction of the DRRs")
        ->capture_default_str();
    app.add_option("--seed", o.seed, "seed of poses and noise")->capture_default_str();
    app.add_option("--csv", o.csv, "also write the rows as CSV");
    app.add_option("--svg", o.svg, "also write the plot (SVG)");
    app.add_option("--markdown", o.markdown, "also write the table to this file");
    app.add_option("--cases", o.cases, "also write every registration (truth, found, mTRE, time, outcome) as CSV");
    return drr::tools::parse_and_run(app, argc, argv, "drr-register-bench", [&] { return run(o); });
}
