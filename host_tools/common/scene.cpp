// SPDX-License-Identifier: Apache-2.0
#include "common/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "common/names.hpp"
#include "common/parse.hpp"
#include "common/session.hpp"

namespace drr::tools {
namespace {

using nlohmann::json;

constexpr double default_rotation_deg = 5.0;
constexpr double default_translation_mm = 10.0;

[[noreturn]] void fail(const std::string &where, const std::string &what) {
    throw std::runtime_error(where + ": " + what);
}

// Refuses keys outside `allowed`, so that a misspelt key is an error and not a silent default.
void only_keys(const json &object, const std::set<std::string> &allowed, const std::string &where) {
    if (!object.is_object()) fail(where, "must be a JSON object");
    for (auto it = object.begin(); it != object.end(); ++it)
        if (allowed.count(it.key()) == 0) fail(where, "unknown key '" + it.key() + "'");
}

double number(const json &value, const std::string &where) {
    if (!value.is_number()) fail(where, "must be a number");
    const double x = value.get<double>();
    if (!std::isfinite(x)) fail(where, "must be finite");
    return x;
}

// An integer in lo..hi (found by fuzzing: "cols": 2222222222222222512 wrapped to an int).
int integer(const json &value, const std::string &where, int lo, int hi) {
    if (!value.is_number_integer()) fail(where, "must be an integer");
    // An unsigned value beyond the int64 range is out of range anyway.
    const bool big = value.is_number_unsigned() && value.get<std::uint64_t>() > std::uint64_t(INT64_MAX);
    const std::int64_t x = big ? INT64_MAX : value.get<std::int64_t>();
    if (x < lo || x > hi) fail(where, "must be " + std::to_string(lo) + ".." + std::to_string(hi));
    return int(x);
}

int pixels(const json &value, const std::string &where) { return integer(value, where, 1, DRR_MAX_DETECTOR_PIXELS); }

template <std::size_t N>
std::array<double, N> numbers(const json &value, const std::string &where) {
    if (!value.is_array() || value.size() != N) fail(where, "must be an array of " + std::to_string(N) + " numbers");
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = number(value[i], where + "[" + std::to_string(i) + "]");
    return out;
}

void copy3(const std::array<double, 3> &from, double *to) { std::copy(from.begin(), from.end(), to); }

drr_view gantry_view(double sad, double sid, double gantry, int cols, int rows, double pixel) {
    drr_view view;
    check(drr_view_from_gantry(sad, sid, gantry, cols, rows, pixel, &view), "drr_view_from_gantry");
    return view;
}

// drr_set_view()'s rules for an explicit view (drr.h; lib/drr/common/geometry.cpp, check_view), checked
// here so that a bad view is refused naming its file, index and key, not later as a bare status.
// The parser holds no context: the rules are mirrored, with the library's documented tolerance.
constexpr double axis_tolerance = 1e-6;  // drr.h, drr_set_view(): unit and orthogonal axes within 1e-6

double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

void within_coordinates(const double *values, int count, const std::string &where) {
    for (int i = 0; i < count; ++i)
        if (std::abs(values[i]) > DRR_MAX_COORDINATE_MM)
            fail(where + "[" + std::to_string(i) + "]", format("must be within +-%g mm", DRR_MAX_COORDINATE_MM));
}

void check_explicit_view(const drr_view &view, const std::string &where) {
    for (int i = 0; i < 2; ++i)
        if (!(view.pixel_mm[i] > 0.0)) fail(where + ".pixel_mm[" + std::to_string(i) + "]", "must be > 0 mm");
    within_coordinates(view.source_mm, 3, where + ".source_mm");
    within_coordinates(view.detector_center_mm, 3, where + ".detector_center_mm");
    const double extent = std::max(double(view.cols) * view.pixel_mm[0], double(view.rows) * view.pixel_mm[1]);
    if (extent > DRR_MAX_COORDINATE_MM)
        fail(where + ".pixel_mm",
             format("the detector (cols x pixel_mm, rows x pixel_mm) exceeds %g mm a side", DRR_MAX_COORDINATE_MM));
    const auto unit = [&](const char *key, const double *axis) {
        const double length = std::sqrt(dot3(axis, axis));
        if (!(std::abs(length - 1.0) <= axis_tolerance))
            fail(where + "." + key,
                 format("must be a unit vector (length %.9g, tolerance %g)", length, axis_tolerance));
    };
    unit("detector_u", view.detector_u);
    unit("detector_v", view.detector_v);
    const double cosine = dot3(view.detector_u, view.detector_v);
    if (!(std::abs(cosine) <= axis_tolerance))
        fail(where + ".detector_v",
             format("not orthogonal to detector_u (dot product %.9g, tolerance %g)", cosine, axis_tolerance));
    // The source must stand off the detector plane: farther than the tolerance times the detector's
    // larger side (at least 1 mm), as drr_set_view() measures it.
    const double *u = view.detector_u, *v = view.detector_v;
    const double normal[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double offset[3] = {view.source_mm[0] - view.detector_center_mm[0],
                              view.source_mm[1] - view.detector_center_mm[1],
                              view.source_mm[2] - view.detector_center_mm[2]};
    const double distance = std::abs(dot3(normal, offset)) / std::sqrt(dot3(normal, normal));
    const double least = axis_tolerance * std::max(1.0, extent);
    if (!(distance > least))
        fail(where + ".source_mm",
             format("on the detector plane (%.9g mm from it, must be more than %g mm)", distance, least));
}

// A view's "output" (drr_view_output): {"polynomial": [c1, ...]} or {"table": [[p, value], ...]},
// with "intensity_scale" for the intensity scale * exp(-value). Checked by drr.h's rules here, so
// that a mistake is named by its key.
drr_view_output read_output(const json &j, const std::string &where) {
    only_keys(j, {"polynomial", "table", "intensity_scale"}, where);
    drr_view_output o = line_integral_output();
    if (j.contains("polynomial") && j.contains("table")) fail(where, "give a polynomial or a table, not both");
    const auto count_of = [&where](const json &a, const std::string &key, std::size_t least) {
        if (!a.is_array() || a.size() < least || a.size() > DRR_MAX_OUTPUT_TERMS)
            fail(where + "." + key, "must be an array of " + std::to_string(least) + ".." +
                                        std::to_string(DRR_MAX_OUTPUT_TERMS) + " entries");
        return int32_t(a.size());
    };
    if (j.contains("polynomial")) {
        o.mapping = DRR_MAPPING_POLYNOMIAL;
        o.count = count_of(j["polynomial"], "polynomial", 1);
        for (int32_t k = 0; k < o.count; ++k) {
            const std::string key = where + ".polynomial[" + std::to_string(k) + "]";
            o.coefficients[k] = number(j["polynomial"][std::size_t(k)], key);
            if (std::abs(o.coefficients[k]) > 1e6) fail(key, "must be within +-1e6");
        }
    }
    if (j.contains("table")) {
        o.mapping = DRR_MAPPING_TABLE;
        o.count = count_of(j["table"], "table", 2);
        for (int32_t k = 0; k < o.count; ++k) {
            const std::string key = where + ".table[" + std::to_string(k) + "]";
            const std::array<double, 2> point = numbers<2>(j["table"][std::size_t(k)], key);
            if (point[0] < 0.0 || (k > 0 && !(point[0] >= o.table_p[k - 1] + 1e-6)))
                fail(key, "line integrals must be >= 0 and increase by at least 1e-6 from point to point");
            if (std::abs(point[1]) > DRR_MAX_LINE_INTEGRAL) fail(key, "the value must be within +-1e9");
            o.table_p[k] = point[0];
            o.table_value[k] = point[1];
        }
    }
    if (j.contains("intensity_scale")) {
        o.intensity = 1;
        o.intensity_scale = number(j["intensity_scale"], where + ".intensity_scale");
        if (!(o.intensity_scale > 0.0 && o.intensity_scale <= 1e9))
            fail(where + ".intensity_scale", "must be in (0, 1e9]");
    }
    return o;
}

json output_json(const drr_view_output &o) {
    json j = json::object();
    if (o.mapping == DRR_MAPPING_POLYNOMIAL)
        j["polynomial"] = std::vector<double>(o.coefficients, o.coefficients + o.count);
    if (o.mapping == DRR_MAPPING_TABLE) {
        json table = json::array();
        for (int32_t k = 0; k < o.count; ++k) table.push_back({o.table_p[k], o.table_value[k]});
        j["table"] = table;
    }
    if (o.intensity) j["intensity_scale"] = o.intensity_scale > 0.0 ? o.intensity_scale : 1.0;
    return j;
}

drr_view read_view(const json &j, const std::string &where) {
    if (j.contains("gantry_deg")) {
        only_keys(j, {"gantry_deg", "sad_mm", "sid_mm", "cols", "rows", "pixel_mm", "output", "radiograph"}, where);
        for (const char *key : {"sad_mm", "sid_mm", "cols", "rows", "pixel_mm"})
            if (!j.contains(key)) fail(where, std::string("a gantry view needs '") + key + "'");
        drr_view view;
        const drr_status status =
            drr_view_from_gantry(number(j["sad_mm"], where + ".sad_mm"), number(j["sid_mm"], where + ".sid_mm"),
                                 number(j["gantry_deg"], where + ".gantry_deg"), pixels(j["cols"], where + ".cols"),
                                 pixels(j["rows"], where + ".rows"), number(j["pixel_mm"], where + ".pixel_mm"), &view);
        if (status != DRR_OK) fail(where, drr_status_string(status));
        return view;
    }
    only_keys(j,
              {"source_mm", "detector_center_mm", "detector_u", "detector_v", "pixel_mm", "cols", "rows", "output",
               "radiograph"},
              where);
    for (const char *key : {"source_mm", "detector_center_mm", "detector_u", "detector_v", "pixel_mm", "cols", "rows"})
        if (!j.contains(key)) fail(where, std::string("an explicit view needs '") + key + "' (or use gantry_deg)");
    drr_view view{};
    copy3(numbers<3>(j["source_mm"], where + ".source_mm"), view.source_mm);
    copy3(numbers<3>(j["detector_center_mm"], where + ".detector_center_mm"), view.detector_center_mm);
    copy3(numbers<3>(j["detector_u"], where + ".detector_u"), view.detector_u);
    copy3(numbers<3>(j["detector_v"], where + ".detector_v"), view.detector_v);
    const std::array<double, 2> pitch = numbers<2>(j["pixel_mm"], where + ".pixel_mm");
    view.pixel_mm[0] = pitch[0];
    view.pixel_mm[1] = pitch[1];
    view.cols = pixels(j["cols"], where + ".cols");
    view.rows = pixels(j["rows"], where + ".rows");
    check_explicit_view(view, where);
    return view;
}

drr_search_space read_search(const json &j, const std::string &where) {
    only_keys(j, {"rotation_deg", "translation_mm", "lo", "hi"}, where);
    const bool bounds = j.contains("lo") || j.contains("hi");
    if (bounds && (j.contains("rotation_deg") || j.contains("translation_mm")))
        fail(where, "give either lo/hi or rotation_deg/translation_mm, not both");
    drr_search_space s = symmetric_search(default_rotation_deg, default_translation_mm);
    if (bounds) {
        if (!j.contains("lo") || !j.contains("hi")) fail(where, "lo and hi go together");
        const std::array<double, 6> lo = numbers<6>(j["lo"], where + ".lo"), hi = numbers<6>(j["hi"], where + ".hi");
        for (int k = 0; k < 6; ++k) {
            if (!(lo[k] <= hi[k])) fail(where, "lo must not exceed hi (entry " + std::to_string(k) + ")");
            s.lo[k] = lo[k];
            s.hi[k] = hi[k];
        }
        return s;
    }
    const auto half_widths = [&](const char *key, int first) {
        if (!j.contains(key)) return;
        const std::array<double, 3> h = numbers<3>(j[key], where + "." + key);
        for (int a = 0; a < 3; ++a) {
            if (h[a] < 0.0) fail(where + "." + key, "half-widths must be >= 0");
            s.lo[first + a] = -h[a];
            s.hi[first + a] = h[a];
        }
    };
    half_widths("rotation_deg", 0);
    half_widths("translation_mm", 3);
    return s;
}

SlabSpec read_slab(const json &j, const std::string &where) {
    only_keys(j, {"focal_mm", "image_mm", "value_type", "file", "loaded", "target_psnr_db", "target_worst_psnr_db",
                   "target_max_error", "fit_supersample"},
              where);
    SlabSpec slab;
    if (j.contains("focal_mm")) slab.focal_mm = number(j["focal_mm"], where + ".focal_mm");
    if (j.contains("image_mm")) slab.image_mm = number(j["image_mm"], where + ".image_mm");
    if (!(slab.focal_mm > 0.0) || !(slab.image_mm > 0.0)) fail(where, "sample spacings must be > 0");
    if (j.contains("value_type")) {
        if (!j["value_type"].is_string()) fail(where + ".value_type", "must be \"f32\", \"f16\" or \"u16\"");
        try {
            slab.value_type = slab_value_type_from_name(j["value_type"].get<std::string>());
        } catch (const std::invalid_argument &e) {
            fail(where + ".value_type", e.what());
        }
    }
    if (j.contains("file")) {
        if (!j["file"].is_string()) fail(where + ".file", "must be a string");
        slab.file = j["file"].get<std::string>();
    }
    if (j.contains("loaded")) {
        if (!j["loaded"].is_boolean()) fail(where + ".loaded", "must be true or false");
        slab.loaded = j["loaded"].get<bool>();
    }
    // A target replaces the spacings: drr-slab plans them from measurements (slab_planner.hpp).
    if (j.contains("target_psnr_db")) {
        slab.target_psnr_db = number(j["target_psnr_db"], where + ".target_psnr_db");
        if (!(slab.target_psnr_db > 0.0 && slab.target_psnr_db <= 120.0))
            fail(where + ".target_psnr_db", "must be above 0 and at most 120 dB");
    }
    if (j.contains("fit_supersample")) {
        const double r = number(j["fit_supersample"], where + ".fit_supersample");
        if (!(r == std::floor(r) && r >= 0.0 && r <= 4.0))
            fail(where + ".fit_supersample", "must be 0 or 1 (point samples) or 2, 3, 4 (fitted)");
        slab.fit_supersample = int(r);
    }
    if (j.contains("target_worst_psnr_db")) {
        slab.target_worst_psnr_db = number(j["target_worst_psnr_db"], where + ".target_worst_psnr_db");
        if (!(slab.target_worst_psnr_db > 0.0 && slab.target_worst_psnr_db <= 120.0))
            fail(where + ".target_worst_psnr_db", "must be above 0 and at most 120 dB");
    }
    if (j.contains("target_max_error")) {
        slab.target_max_error = number(j["target_max_error"], where + ".target_max_error");
        if (!(slab.target_max_error > 0.0 && std::isfinite(slab.target_max_error)))
            fail(where + ".target_max_error", "must be a line integral above 0");
    }
    return slab;
}

Scene scene_from_json(const json &j, const std::string &where) {
    only_keys(j, {"ct", "isocenter_ct_mm", "views", "search_space", "methods", "threads", "trilinear_step_mm", "slab"},
              where);
    Scene scene = default_scene();
    if (j.contains("ct")) {
        const json &ct = j["ct"];
        only_keys(ct, {"file", "units", "mu_water_per_mm", "air_threshold_hu", "patient_setup", "calibration"},
                  where + ".ct");
        if (ct.contains("file")) {
            if (!ct["file"].is_string()) fail(where + ".ct.file", "must be a string (empty: default phantom)");
            scene.ct_file = ct["file"].get<std::string>();
        }
        if (ct.contains("units")) {
            try {
                scene.units = units_from_name(ct["units"].is_string() ? ct["units"].get<std::string>() : "");
            } catch (const std::invalid_argument &e) {
                fail(where + ".ct.units", e.what());
            }
        }
        if (ct.contains("mu_water_per_mm"))
            scene.mu_water_per_mm = number(ct["mu_water_per_mm"], where + ".ct.mu_water_per_mm");
        if (ct.contains("air_threshold_hu"))
            scene.air_threshold_hu = number(ct["air_threshold_hu"], where + ".ct.air_threshold_hu");
        if (ct.contains("calibration")) {
            const json &c = ct["calibration"];
            const std::string key = where + ".ct.calibration";
            if (c.is_string()) {
                scene.calibration_file = c.get<std::string>();
            } else if (c.is_array()) {
                for (const json &point : c) {
                    const std::array<double, 2> p = numbers<2>(point, key);
                    scene.calibration.push_back({p[0], p[1]});
                }
                try {
                    check_calibration_curve(scene.calibration, key);
                } catch (const std::invalid_argument &e) {
                    throw std::runtime_error(e.what());
                }
            } else {
                fail(key, "must be a CSV file name or an array of [HU, mu per mm] points");
            }
        }
        if (ct.contains("patient_setup")) {
            if (!ct["patient_setup"].is_string()) fail(where + ".ct.patient_setup", "must be a string");
            scene.patient_setup = ct["patient_setup"].get<std::string>();
            try {
                if (!scene.patient_setup.empty()) patient_setup_from_name(scene.patient_setup);
            } catch (const std::invalid_argument &e) {
                fail(where + ".ct.patient_setup", e.what());
            }
        }
    }
    if (j.contains("isocenter_ct_mm")) {
        scene.has_isocenter = true;
        scene.isocenter_ct_mm = numbers<3>(j["isocenter_ct_mm"], where + ".isocenter_ct_mm");
    }
    if (j.contains("views")) {
        const json &views = j["views"];
        if (!views.is_array() || views.empty() || views.size() > DRR_MAX_VIEWS)
            fail(where + ".views", "must be an array of 1.." + std::to_string(DRR_MAX_VIEWS) + " views");
        scene.views.clear();
        scene.outputs.clear();
        scene.radiographs.clear();
        for (std::size_t k = 0; k < views.size(); ++k) {
            const std::string key = where + ".views[" + std::to_string(k) + "]";
            scene.views.push_back(read_view(views[k], key));
            scene.outputs.push_back(views[k].contains("output") ? read_output(views[k]["output"], key + ".output")
                                                                : line_integral_output());
            if (views[k].contains("radiograph") && !views[k]["radiograph"].is_string())
                fail(key + ".radiograph", "must be a string (a radiograph file of this view)");
            scene.radiographs.push_back(views[k].value("radiograph", std::string()));
        }
    }
    if (j.contains("search_space")) scene.search = read_search(j["search_space"], where + ".search_space");
    if (j.contains("methods")) {
        const json &methods = j["methods"];
        if (!methods.is_array() || methods.empty()) fail(where + ".methods", "must be a non-empty array of names");
        scene.features = 0;
        for (const json &m : methods) {
            if (!m.is_string()) fail(where + ".methods", "names must be strings");
            try {
                scene.features |= feature_of_method(method_from_name(m.get<std::string>()));
            } catch (const std::invalid_argument &e) {
                fail(where + ".methods", e.what());
            }
        }
    }
    if (j.contains("threads")) {
        scene.threads = integer(j["threads"], where + ".threads", 1, DRR_MAX_THREADS);
    }
    if (j.contains("trilinear_step_mm")) {
        scene.trilinear_step_mm = number(j["trilinear_step_mm"], where + ".trilinear_step_mm");
        if (scene.trilinear_step_mm != 0.0 &&
            !(scene.trilinear_step_mm >= DRR_MIN_SPACING_MM && scene.trilinear_step_mm <= DRR_MAX_COORDINATE_MM))
            fail(where + ".trilinear_step_mm", "must be 0 (the smallest voxel spacing) or " +
                                                   format("%g..%g mm", DRR_MIN_SPACING_MM, DRR_MAX_COORDINATE_MM));
    }
    if (j.contains("slab")) scene.slab = read_slab(j["slab"], where + ".slab");
    return scene;
}

json view_json(const drr_view &v) {
    return json{{"source_mm", {v.source_mm[0], v.source_mm[1], v.source_mm[2]}},
                {"detector_center_mm", {v.detector_center_mm[0], v.detector_center_mm[1], v.detector_center_mm[2]}},
                {"detector_u", {v.detector_u[0], v.detector_u[1], v.detector_u[2]}},
                {"detector_v", {v.detector_v[0], v.detector_v[1], v.detector_v[2]}},
                {"pixel_mm", {v.pixel_mm[0], v.pixel_mm[1]}},
                {"cols", v.cols},
                {"rows", v.rows}};
}

}  // namespace

drr_search_space symmetric_search(double rotation_deg, double translation_mm) {
    drr_search_space s;
    for (int k = 0; k < 6; ++k) {
        const double half = k < 3 ? rotation_deg : translation_mm;
        s.lo[k] = -half;
        s.hi[k] = half;
    }
    return s;
}

Scene default_scene() {
    Scene scene;
    scene.views.push_back(gantry_view(1000.0, 1500.0, 0.0, 512, 512, 400.0 / 512.0));
    scene.search = symmetric_search(default_rotation_deg, default_translation_mm);
    scene.features = DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR | DRR_FEATURE_LIGHTFIELD;
    return scene;
}

Scene parse_scene(const std::string &text, const std::string &path) {
    json j;
    try {
        j = json::parse(text);
    } catch (const json::exception &e) {
        throw std::runtime_error(path + ": not valid JSON: " + e.what());
    }
    Scene scene = scene_from_json(j, path);
    scene.directory = std::filesystem::path(path).parent_path().string();
    return scene;
}

Scene load_scene(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open the scene file");
    std::ostringstream text;
    text << in.rdbuf();
    if (!in && !in.eof()) throw std::runtime_error(path + ": cannot read the scene file");
    return parse_scene(text.str(), path);
}

std::string scene_json(const Scene &scene) {
    json views = json::array();
    for (std::size_t k = 0; k < scene.views.size(); ++k) {
        json view = view_json(scene.views[k]);
        const drr_view_output o = scene_output(scene, k);
        if (o.mapping != DRR_MAPPING_NONE || o.intensity) view["output"] = output_json(o);
        if (k < scene.radiographs.size() && !scene.radiographs[k].empty()) view["radiograph"] = scene.radiographs[k];
        views.push_back(view);
    }
    json methods = json::array();
    if (scene.features & DRR_FEATURE_SIDDON) methods.push_back("siddon");
    if (scene.features & DRR_FEATURE_TRILINEAR) methods.push_back("trilinear");
    if (scene.features & DRR_FEATURE_LIGHTFIELD) methods.push_back("lightfield");
    json j{{"ct",
            {{"file", scene.ct_file},
             {"units", scene.units == Units::hu ? "hu" : "mu"},
             {"mu_water_per_mm", scene.mu_water_per_mm},
             {"air_threshold_hu", scene.air_threshold_hu}}},
           {"views", views},
           {"search_space", {{"lo", scene.search.lo}, {"hi", scene.search.hi}}},
           {"methods", methods},
           {"threads", scene.threads},
           {"trilinear_step_mm", scene.trilinear_step_mm},
           {"slab",
            {{"focal_mm", scene.slab.focal_mm},
             {"image_mm", scene.slab.image_mm},
             {"value_type", slab_value_type_name(scene.slab.value_type)},
             {"file", scene.slab.file},
             {"loaded", scene.slab.loaded}}}};
    if (scene.slab.target_psnr_db > 0.0) j["slab"]["target_psnr_db"] = scene.slab.target_psnr_db;
    if (scene.slab.fit_supersample > 0) j["slab"]["fit_supersample"] = scene.slab.fit_supersample;
    if (scene.slab.target_worst_psnr_db > 0.0) j["slab"]["target_worst_psnr_db"] = scene.slab.target_worst_psnr_db;
    if (scene.slab.target_max_error > 0.0) j["slab"]["target_max_error"] = scene.slab.target_max_error;
    if (!scene.patient_setup.empty()) j["ct"]["patient_setup"] = scene.patient_setup;
    if (!scene.calibration_file.empty()) j["ct"]["calibration"] = scene.calibration_file;
    if (!scene.calibration.empty()) {
        json points = json::array();
        for (const drr_calibration_point &p : scene.calibration) points.push_back({p.hu, p.mu_per_mm});
        j["ct"]["calibration"] = points;
    }
    if (scene.has_isocenter) j["isocenter_ct_mm"] = scene.isocenter_ct_mm;
    return j.dump(2) + "\n";
}

drr_view_output line_integral_output() {
    drr_view_output none;
    std::memset(&none, 0, sizeof none);
    none.struct_size = sizeof none;
    return none;
}

drr_view_output scene_output(const Scene &scene, std::size_t k) {
    return k < scene.outputs.size() ? scene.outputs[k] : line_integral_output();
}

void set_scene_views(Session &session, const Scene &scene) {
    for (std::size_t k = 0; k < scene.views.size(); ++k) {
        session.set_view(int(k), scene.views[k]);
        session.set_view_output(int(k), scene_output(scene, k));
    }
}

bool scene_has_calibration(const Scene &scene) { return !scene.calibration_file.empty() || !scene.calibration.empty(); }

namespace {

// A path of the scene file's, relative to its folder.
std::string in_scene_folder(const Scene &scene, std::string path) {
    if (!path.empty() && std::filesystem::path(path).is_relative() && !scene.directory.empty())
        path = (std::filesystem::path(scene.directory) / path).string();
    return path;
}

}  // namespace

std::string scene_ct_path(const Scene &scene) { return in_scene_folder(scene, scene.ct_file); }

std::string scene_calibration_path(const Scene &scene) { return in_scene_folder(scene, scene.calibration_file); }

std::string scene_radiograph_path(const Scene &scene, std::size_t k) {
    return k < scene.radiographs.size() ? in_scene_folder(scene, scene.radiographs[k]) : std::string();
}

CtInput load_scene_ct(const Scene &scene) {
    CtRequest request;
    request.path = scene_ct_path(scene);
    request.units = scene.units;
    request.mu_water_per_mm = scene.mu_water_per_mm;
    request.air_threshold_hu = scene.air_threshold_hu;
    request.patient_setup = scene.patient_setup;
    request.calibration = scene.calibration_file.empty()
                              ? scene.calibration
                              : read_calibration_curve(scene_calibration_path(scene));
    return load_ct(request);
}

std::array<double, 3> scene_isocenter(const Scene &scene, const CtInput &ct) {
    return ct.in_ct_frame(scene.has_isocenter ? scene.isocenter_ct_mm : ct.voxels.centre_mm());
}

drr_config scene_config(const Scene &scene, uint64_t slab_bytes) {
    int cols = 1, rows = 1;
    for (const drr_view &v : scene.views) {
        cols = std::max(cols, v.cols);
        rows = std::max(rows, v.rows);
    }
    drr_config config =
        make_config(scene.threads, int(scene.views.size()), cols, rows, scene.features, scene.trilinear_step_mm);
    if ((scene.features & DRR_FEATURE_LIGHTFIELD) && scene.slab.loaded) config.slab_buffer_bytes = slab_bytes;
    config.calibration = scene_has_calibration(scene) ? 1 : 0;
    return config;
}

std::string scene_slab_path(const Scene &scene, int view, const std::string &pattern) {
    std::string path = pattern.empty() ? scene.slab.file : pattern;
    const std::string key = "{view}";
    for (std::size_t at = path.find(key); at != std::string::npos; at = path.find(key))
        path.replace(at, key.size(), std::to_string(view));
    return pattern.empty() ? in_scene_folder(scene, path) : path;
}

namespace {

const Named<int32_t> slab_value_types[] = {{"f32", DRR_SLAB_F32}, {"f16", DRR_SLAB_F16}, {"u16", DRR_SLAB_U16}};

}  // namespace

int32_t slab_value_type_from_name(const std::string &name) {
    return value_named(slab_value_types, name, "slab value type");
}
const char *slab_value_type_name(int32_t type) { return name_of(slab_value_types, type); }

}  // namespace drr::tools
