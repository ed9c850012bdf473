// SPDX-License-Identifier: Apache-2.0
#pragma once
// A scene: one CT, its isocentre, the imagers, the search space of a registration, the methods
// it uses and how its light slabs are sampled. Every host tool reads it (--scene FILE, JSON; the
// format is in docs/tools.md, "Scene files"); without a file the tools use default_scene().
// From a scene the tools derive the firmware configuration that holds what it needs, no more.
#include <array>
#include <string>
#include <vector>

#include "common/ct_input.hpp"
#include "drr/drr.h"

namespace drr::tools {

struct SlabSpec {
    // The default scene's sampling: PSNR 46 dB against Siddon from 225 MiB (docs/benchmarks.md,
    // "Light fields: error against run time"); the image-plane spacing decides the error most.
    double focal_mm = 10.0;   // sample spacing on the focal plane
    double image_mm = 0.75;   // sample spacing on the image plane (at the isocentre)
    int32_t value_type = DRR_SLAB_U16;
    std::string file = "slab-view{view}.slab";  // where drr-slab writes view k's slab ({view} -> k)
    bool loaded = false;                        // the controller copies slabs into the context (else borrows them)
    // 0 or 1: samples are the line integrals of the lattice's rays; r in 2..4: each slice is
    // least-squares fitted to one rendered r times finer along s and t (slab_fit.hpp), which
    // lowers the error at steps and kinks at no run-time cost and r^2 times the build's rays.
    int fit_supersample = 0;
    // What the light field must reach on the scene's CT (0: no target, the spacings above are
    // used as they are): the median PSNR against Siddon over the measured poses, the worst
    // pose's PSNR, the largest absolute error (line-integral units), any of them. With one,
    // drr-slab chooses the spacings.
    double target_psnr_db = 0.0;
    double target_worst_psnr_db = 0.0;
    double target_max_error = 0.0;
    bool has_target() const { return target_psnr_db > 0.0 || target_worst_psnr_db > 0.0 || target_max_error > 0.0; }
};

struct Scene {
    std::string ct_file;  // MetaImage; empty: the embedded default torso phantom
    Units units = Units::hu;
    double mu_water_per_mm = 0.0;   // 0: library default
    double air_threshold_hu = 0.0;  // 0: library default
    std::string patient_setup;      // HFS, FFS, HFP, FFP; "": a series' own, else the room frame (load_ct)
    std::string calibration_file;   // CSV of the HU-to-mu curve (io/calibration_csv.hpp); or
    std::vector<drr_calibration_point> calibration;  // the curve given in the scene; both empty: none
    bool has_isocenter = false;     // else the volume centre
    std::array<double, 3> isocenter_ct_mm{0, 0, 0};  // in the CT file's frame (a plan's isocentre)
    std::vector<drr_view> views;
    std::vector<drr_view_output> outputs;  // of views[k] when k < size (else the line integral as it is)
    std::vector<std::string> radiographs;  // views[k]'s radiograph file when k < size and not empty
    drr_search_space search{};
    uint32_t features = 0;  // DRR_FEATURE_* of the methods it uses
    int threads = 2;
    double trilinear_step_mm = 0.0;
    SlabSpec slab;
    std::string directory;  // of the scene file: relative paths in it start here
};

// The default scene: torso phantom, one view at gantry 0 (SAD 1000, SID 1500, 512^2 pixels of
// 400/512 mm), +-5 degrees and +-10 mm, all three methods, slab sampled 10 mm / 0.75 mm in uint16.
Scene default_scene();

// Poses within +-rotation_deg about each axis and +-translation_mm along each.
drr_search_space symmetric_search(double rotation_deg, double translation_mm);

// Reads a scene file; throws std::runtime_error naming the file and the key on any error
// (unknown keys included: a typo must not silently fall back to a default).
Scene load_scene(const std::string &path);

// The same from the file's text; `path` names it in messages and gives the scene's directory.
Scene parse_scene(const std::string &text, const std::string &path);

// The scene in JSON, as load_scene() reads it.
std::string scene_json(const Scene &scene);

// Whether the scene reads its CT through a calibration curve (in the file or given in the scene).
bool scene_has_calibration(const Scene &scene);

// The output that leaves every pixel the line integral it is (drr_view_output all zero).
drr_view_output line_integral_output();

// What view k's pixels hold: its output in the scene, else the line integral as it is.
drr_view_output scene_output(const Scene &scene, std::size_t k);

// Sets every view of the scene in `session`, each with its output.
class Session;
void set_scene_views(Session &session, const Scene &scene);

// The scene's CT file or series folder, relative to the scene's folder; "" for the default phantom.
std::string scene_ct_path(const Scene &scene);

// The scene's calibration curve CSV file, relative to the scene's folder; "" when it has none (or gives its points).
std::string scene_calibration_path(const Scene &scene);

// View k's radiograph file ("radiograph" in the scene), relative to the scene's folder; "" when none.
std::string scene_radiograph_path(const Scene &scene, std::size_t k);

// The CT of the scene (its file, or the default phantom), with its curve.
CtInput load_scene_ct(const Scene &scene);

// The isocentre the scene puts the CT at: its own, or the centre of `ct`; in the firmware's CT
// frame (turned by the patient setup), as drr_set_volume() takes it.
std::array<double, 3> scene_isocenter(const Scene &scene, const CtInput &ct);

// The firmware configuration of the scene for a controller: its views, largest detector,
// methods and threads; with light fields loaded into the context, slab_bytes per view.
drr_config scene_config(const Scene &scene, uint64_t slab_bytes);

// `file` with "{view}" replaced by the view index, relative to the scene's directory.
std::string scene_slab_path(const Scene &scene, int view, const std::string &pattern = "");

// DRR_SLAB_* from "f32", "f16" or "u16" and back; throws std::invalid_argument otherwise.
int32_t slab_value_type_from_name(const std::string &name);
const char *slab_value_type_name(int32_t type);

}  // namespace drr::tools
