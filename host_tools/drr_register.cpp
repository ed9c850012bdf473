// SPDX-License-Identifier: Apache-2.0
// drr-register: the pose of a CT that makes its DRRs match given radiographs (one per view of the
// scene), found by drr_register(); prints the correction from the start pose.
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/couch_correction.hpp"
#include "common/parse.hpp"
#include "common/register_setup.hpp"
#include "common/registration_overlay.hpp"
#include "common/scene.hpp"
#include "common/scene_radiographs.hpp"
#include "common/session.hpp"
#include "common/slab_file.hpp"
#include "common/tool_main.hpp"

namespace {

using namespace drr::tools;

struct Options {
    std::string scene;
    std::vector<std::string> radiographs;
    std::string kind = "auto";
    double geometry_tolerance = default_geometry_tolerance_mm;
    std::string start = "0,0,0,0,0,0";
    std::string measure = "ncc";
    std::string method = "siddon";
    std::string optimizer = optimizer_name(default_optimizer);
    int levels = default_register_levels;
    std::vector<std::string> slabs;
    int max_evaluations = 1000;
    double max_seconds = 0.0;
    int threads = 0;
    std::string couch = "6dof";
    double min_similarity = 0.0;
    std::string overlay;
    bool json = false;
};

const char *const *parameter_names = pose_parameter_names;

// A JSON array of strings (file paths), with quotes, backslashes and control characters escaped.
std::string json_strings(const std::vector<std::string> &items) {
    std::string out = "[";
    for (const std::string &item : items) {
        out += out.size() > 1 ? ", \"" : "\"";
        for (const char c : item) {
            if (c == '"' || c == '\\') out += '\\';
            if (static_cast<unsigned char>(c) < 0x20) out += format("\\u%04x", unsigned(c));
            else out += c;
        }
        out += '"';
    }
    return out + "]";
}

// The pitch and roll a 4-DoF couch leaves: a search of all six parameters from the pose found
// with rx and ry held, whose pitch and roll beyond it the couch cannot make.
drr_register_result free_search(drr_context *ctx, const std::vector<const float *> &images,
                                drr_register_params params, const drr_search_space &search, const drr_pose &from) {
    params.search = search;
    params.coarse_method = 0;
    drr_register_result result;
    check(drr_register(ctx, images.data(), &params, &from, &result), "drr_register (the residuals' search)");
    return result;
}

int run(const Options &o) {
    Scene scene = o.scene.empty() ? default_scene() : load_scene(o.scene);
    if (o.threads > 0) scene.threads = o.threads;
    const int32_t method = method_from_name(o.method), measure = measure_from_name(o.measure);
    // Without a scene file, DICOM radiographs bring their own views; with one, they are checked against it.
    const std::vector<SceneRadiograph> radiographs = load_scene_radiographs(
        scene, o.radiographs, radiograph_meaning_from_name(o.kind), o.scene.empty(), o.geometry_tolerance);
    const int views = int(radiographs.size());
    if (!o.json) std::printf("%s", describe_radiographs(radiographs).c_str());

    CtInput ct = load_scene_ct(scene);
    const std::array<double, 3> iso = scene_isocenter(scene, ct);
    std::vector<std::string> slab_paths;
    std::uint64_t slab_bytes = 0;
    if (method == DRR_METHOD_LIGHTFIELD)
        for (int v = 0; v < views; ++v) {
            slab_paths.push_back(std::size_t(v) < o.slabs.size() ? o.slabs[std::size_t(v)] : scene_slab_path(scene, v));
            slab_bytes = std::max<std::uint64_t>(
                slab_bytes, read_slab_header_file(slab_paths.back()).payload_bytes + DRR_SLAB_HEADER_BYTES);
        }
    Session session(register_config(scene, method, slab_bytes));
    session.set_volume(ct.volume, iso.data());
    set_scene_views(session, scene);
    std::vector<SlabBlob> slabs;
    for (int v = 0; v < int(slab_paths.size()); ++v)
        slabs.push_back(attach_slab_file(session, scene.slab.loaded, v, slab_paths[std::size_t(v)]));

    drr_register_params params = scene_register_params(scene, measure, method, views, o.max_evaluations);
    params.optimizer = optimizer_from_name(o.optimizer);
    params.levels = o.levels;
    params.max_seconds = o.max_seconds;
    params.clock = &steady_seconds;
    params.min_similarity = o.min_similarity;
    std::vector<const float *> pointers;
    for (const SceneRadiograph &r : radiographs) pointers.push_back(r.image.pixels.data());
    const drr_pose start = parse_pose(o.start);
    const CouchDof dof = couch_dof_from_name(o.couch);
    const drr_search_space scene_search = params.search;
    params.search = couch_search_space(scene_search, start, dof);
    drr_register_result result;
    check(drr_register(session.context(), pointers.data(), &params, &start, &result), "drr_register");
    drr_register_result residual{};
    if (dof == CouchDof::four) residual = free_search(session.context(), pointers, params, scene_search, result.pose);
    const CouchCorrection couch = couch_correction(result.pose, residual.pose, start, dof);
    const std::vector<std::string> doubts = doubt_names(result.doubts);
    std::string doubt_line = "doubts: none";
    for (std::size_t k = 0; k < doubts.size(); ++k) doubt_line = (k ? doubt_line + ", " : "DOUBTED: ") + doubts[k];
    if (o.min_similarity == 0.0) doubt_line += " (similarity not checked: no --min-similarity)";
    std::vector<std::string> overlays;
    if (!o.overlay.empty())
        overlays = write_registration_overlays(
            session, method, radiographs, start, result.pose,
            {couch_summary(couch),
             format("%s, %s: %s after %d evaluations, similarity %.4f; %s", method_name(method), measure_name(measure),
                    outcome_name(result.outcome), result.evaluations, result.similarity, doubt_line.c_str())},
            o.overlay);

    const std::array<double, 6> from = pose_values(start), to = pose_values(result.pose);
    // JSON pieces: the parameters whose bit is set, and one number per parameter.
    const auto names_of = [](uint32_t bits) {
        std::string out = "[";
        for (int k = 0; k < 6; ++k)
            if (bits & (1u << k)) out += std::string(out.size() > 1 ? ", " : "") + "\"" + parameter_names[k] + "\"";
        return out + "]";
    };
    const auto object_of = [](const double *x, const char *pattern) {
        std::string out = "{";
        for (int k = 0; k < 6; ++k)
            out += std::string(k ? ", " : "") + "\"" + parameter_names[k] + "\": " + format(pattern, x[k]);
        return out + "}";
    };
    double correction[6];
    for (int k = 0; k < 6; ++k) correction[k] = to[k] - from[k];
    if (o.json) {
        std::printf(
            "{\"outcome\": \"%s\", \"pose\": %s, \"correction\": %s, \"at_bound\": %s, \"weak\": %s, "
            "\"firmness\": %s, \"similarity\": %.9f, \"measure\": \"%s\", \"method\": \"%s\", "
            "\"optimizer\": \"%s\", \"levels\": %d, \"evaluations\": %d, \"coarse_evaluations\": %d, "
            "\"drrs\": %d, \"seconds\": %.6f, \"doubts\": %s, %s%s, \"overlays\": %s}\n",
            outcome_name(result.outcome), object_of(to.data(), "%.6f").c_str(), object_of(correction, "%.6f").c_str(),
            names_of(result.at_bound).c_str(), names_of(result.weak).c_str(),
            object_of(result.firmness, "%.6g").c_str(), result.similarity, measure_name(measure), method_name(method),
            optimizer_name(params.optimizer), result.levels, result.evaluations, result.coarse_evaluations, result.drrs,
            result.seconds, json_strings(doubts).c_str(), couch_json(couch).c_str(),
            dof == CouchDof::four ? format(", \"residual_search\": {\"pose\": %s, \"similarity\": %.9f, "
                                           "\"evaluations\": %d, \"outcome\": \"%s\"}",
                                           object_of(pose_values(residual.pose).data(), "%.6f").c_str(),
                                           residual.similarity, residual.evaluations, outcome_name(residual.outcome))
                                        .c_str()
                                  : "",
            json_strings(overlays).c_str());
        return 0;
    }
    std::printf(
        "%s: %s after %d evaluations (%d of them binned; %d DRRs, %s, %s, %s, %d levels) in %.3f s, "
        "similarity %.6f\n",
        ct.description.c_str(), outcome_name(result.outcome), result.evaluations, result.coarse_evaluations,
        result.drrs, method_name(method), measure_name(measure), optimizer_name(params.optimizer), result.levels,
        result.seconds, result.similarity);
    std::printf("parameter    start      found      correction  firmness (per mm^2)\n");
    for (int k = 0; k < 6; ++k)
        std::printf("%-10s %9.3f  %9.3f  %+9.3f   %s%s%s\n", parameter_names[k], from[k], to[k], correction[k],
                    result.probed ? format("%.3g", result.firmness[k]).c_str() : "-",
                    (result.weak & (1u << k)) ? "   weakly constrained" : "",
                    (result.at_bound & (1u << k)) ? "   on a bound" : "");
    std::printf("%s\n%s\n", doubt_line.c_str(), couch_summary(couch).c_str());
    if (dof == CouchDof::four)
        std::printf("  (residuals from a search of all six parameters from the pose found: %s after %d evaluations, "
                    "similarity %.6f)\n",
                    outcome_name(residual.outcome), residual.evaluations, residual.similarity);
    for (const std::string &path : overlays) std::printf("wrote %s\n", path.c_str());
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    Options o;
    CLI::App app{
        "drr-register: the CT pose whose DRRs match the radiographs best (one per view of the scene, in "
        "view order), inside the scene's search space."};
    app.add_option("--scene", o.scene, "scene file (JSON); without it, the default scene")->check(CLI::ExistingFile);
    app.add_option("--radiograph", o.radiographs,
                   "radiograph of view 0, 1, ...: a TIFF (float or 16-bit) or a DICOM RT Image, DX or CR file "
                   "(default: the scene's radiograph entries); without --scene, DICOM files give the views")
        ->check(CLI::ExistingFile);
    app.add_option("--kind", o.kind,
                   "what the radiographs hold: auto (TIFF: line integrals; DICOM: its Pixel Intensity "
                   "Relationship), line-integral, or intensity (I / I0, taken -log)")
        ->capture_default_str();
    app.add_option("--geometry-tolerance", o.geometry_tolerance,
                   "mm at the isocentre plane within which a DICOM radiograph's rays must meet the scene "
                   "view's (its source within 4 times this)")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    app.add_option("--start", o.start, "rx,ry,rz,tx,ty,tz: the start pose")->capture_default_str();
    app.add_option("--measure", o.measure, "ncc, gc (gradient correlation) or mi (mutual information)")
        ->capture_default_str();
    app.add_option("--method", o.method, "siddon, trilinear or lightfield")->capture_default_str();
    app.add_option("--optimizer", o.optimizer, "best-neighbour or nelder-mead")->capture_default_str();
    app.add_option("--levels", o.levels, "resolution levels, coarse to fine (1: full resolution only)")
        ->capture_default_str()
        ->check(CLI::Range(1, DRR_MAX_REGISTER_LEVELS));
    app.add_option("--slab", o.slabs, "slab file of view 0, 1, ... (default: the scene's slab.file)")
        ->check(CLI::ExistingFile);
    app.add_option("--max-evaluations", o.max_evaluations, "most poses to try")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000000));
    app.add_option("--max-seconds", o.max_seconds, "wall-time budget (0: none)")->capture_default_str();
    app.add_option("--threads", o.threads, "worker threads (default: the scene's)")->check(CLI::Range(1, 256));
    app.add_option("--couch", o.couch,
                   "the couch's degrees of freedom: 6dof, or 4dof (translations and couch rotation: rx and ry are "
                   "held at --start in the search, and the pitch and roll it cannot make are reported as residuals)")
        ->capture_default_str();
    app.add_option("--min-similarity", o.min_similarity,
                   "the similarity below which the pose found is doubted (drr_register_params.min_similarity: "
                   "what this imager's images give at the truth, less a margin, from commissioning; 0: not checked)")
        ->capture_default_str();
    app.add_option("--overlay", o.overlay,
                   "folder for one PNG per view (view0.png, ...): radiograph and DRR before and after, as "
                   "checkerboards and DRR edges, with the correction printed");
    app.add_flag("--json", o.json, "print the result as one JSON object");
    return drr::tools::parse_and_run(app, argc, argv, "drr-register", [&] { return run(o); });
}
