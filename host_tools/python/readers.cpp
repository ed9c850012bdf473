// SPDX-License-Identifier: Apache-2.0
// drr.CT and drr._drr.Scene: the host tools' own readers (common/ct_input: MetaImage, a DICOM CT
// series with its orientation and Patient Position, the embedded phantom; common/scene: scene
// files), so that Python reads a CT and a scene into the very numbers the tools give the library,
// and its DRRs are bitwise theirs.
#include <cstring>
#include <stdexcept>

#include "binding.hpp"
#include "common/ct_input.hpp"
#include "common/register_setup.hpp"
#include "common/scene.hpp"
#include "io/file_error.hpp"

namespace drr::python {
namespace {

using tools::CtInput;
using tools::Scene;

// A calibration curve's CSV file: a curve it holds that the library would refuse (HU not
// increasing, say) is the file's content refused, drr.FileError naming it, as in a scene file.
std::vector<drr_calibration_point> read_curve_file(const std::string &csv) {
    try {
        return reading(csv, [&] { return tools::read_calibration_curve(csv); });
    } catch (const std::invalid_argument &e) {
        raise_file_error(e.what(), csv);
    }
}

std::unique_ptr<CtInput> read_ct(const py::object &path, const std::string &units, const std::string &patient_setup,
                                 const py::object &calibration, double mu_water_per_mm, double air_threshold_hu) {
    tools::CtRequest request;
    request.path = path.is_none() ? std::string() : path_text(path);
    if (!path.is_none() && request.path.empty()) throw py::value_error("path: a MetaImage file or a DICOM series folder");
    request.units = tools::units_from_name(units);
    request.patient_setup = patient_setup;
    request.mu_water_per_mm = mu_water_per_mm;
    request.air_threshold_hu = air_threshold_hu;
    if (py::isinstance<py::str>(calibration) || py::hasattr(calibration, "__fspath__")) {
        const std::string csv = path_text(calibration);
        request.calibration = read_curve_file(csv);
    } else if (!calibration.is_none()) {
        request.calibration = calibration_from(calibration);
    }
    return reading(request.path, [&] { return std::make_unique<CtInput>(tools::load_ct(request)); });
}

// The voxels as an array of shape (nz, ny, nx) over the CT's own memory (no copy), which holds
// the CT alive; writing it changes what a context that holds the CT renders.
py::array voxels_of(py::object self) {
    CtInput &ct = self.cast<CtInput &>();
    const ct::Volume &v = ct.voxels;
    const std::vector<py::ssize_t> shape{v.dims[2], v.dims[1], v.dims[0]};
    if (v.kind == ct::VoxelKind::i16)
        return py::array_t<int16_t>(shape, const_cast<int16_t *>(v.i16.data()), self);
    return py::array_t<float>(shape, const_cast<float *>(v.f32.data()), self);
}

py::tuple matrix_rows(const double *m) { return py::make_tuple(triple(m), triple(m + 3), triple(m + 6)); }

py::object curve_of(const std::vector<drr_calibration_point> &curve) {
    if (curve.empty()) return py::none();
    py::array_t<double> points({py::ssize_t(curve.size()), py::ssize_t(2)});
    auto p = points.mutable_unchecked<2>();
    for (std::size_t k = 0; k < curve.size(); ++k) {
        p(py::ssize_t(k), 0) = curve[k].hu;
        p(py::ssize_t(k), 1) = curve[k].mu_per_mm;
    }
    return std::move(points);
}

void bind_ct(py::module_ &m, py::class_<Context> &context) {
    py::class_<CtInput>(
        m, "CT",
        "A CT as the host tools read it and give it to the library (drr-render, drr-register, ...): the voxels in "
        "the type drr_set_volume takes, and the grid in the library's CT frame, which is the file's frame turned "
        "by the patient setup into the room's axes (IEC 61217; docs/conventions.md). Made by drr.read_ct.")
        .def(py::init(&read_ct), py::arg("path"), py::arg("units") = "hu", py::arg("patient_setup") = "",
             py::arg("calibration") = py::none(), py::arg("mu_water_per_mm") = 0.0, py::arg("air_threshold_hu") = 0.0,
             "drr.read_ct's reader (see there).")
        .def_property_readonly("voxels", &voxels_of,
                               "int16 HU or float32 mu per mm, shape (nz, ny, nx), C order: the CT's own memory, no copy")
        .def_property_readonly("units", [](const CtInput &ct) { return ct.voxels.kind == ct::VoxelKind::i16 ? "hu" : "mu"; })
        .def_property_readonly("shape", [](const CtInput &ct) {
            return py::make_tuple(ct.voxels.dims[2], ct.voxels.dims[1], ct.voxels.dims[0]);
        }, "(nz, ny, nx)")
        .def_property_readonly("spacing_mm", [](const CtInput &ct) { return triple(ct.volume.spacing_mm); }, "along i, j, k")
        .def_property_readonly("origin_mm", [](const CtInput &ct) { return triple(ct.volume.origin_mm); },
                               "centre of voxel (0, 0, 0), in the CT frame")
        .def_property_readonly("direction", [](const CtInput &ct) { return matrix_rows(ct.volume.direction); },
                               "3 rows of 3, its columns the voxel axes i, j, k in the CT frame")
        .def_property_readonly("patient_setup", [](const CtInput &ct) { return tools::patient_setup_name(ct.setup); },
                               "HFS, FFS, HFP, FFP, or room (the file's frame is the room's)")
        .def_property_readonly("calibration", [](const CtInput &ct) { return curve_of(ct.calibration); },
                               "the HU-to-mu curve the voxels are read through, an (n, 2) array of (hu, mu_per_mm); None: "
                               "the linear formula")
        .def_property_readonly("mu_water_per_mm", [](const CtInput &ct) { return ct.volume.mu_water_per_mm; },
                               "0: the library default")
        .def_property_readonly("air_threshold_hu", [](const CtInput &ct) { return ct.volume.air_threshold_hu; },
                               "0: the library default")
        .def_property_readonly("description", [](const CtInput &ct) { return ct.description; }, "where it came from")
        .def_property_readonly("center_mm", [](const CtInput &ct) { return triple(ct.in_ct_frame(ct.voxels.centre_mm()).data()); },
                               "centre of the volume box in the CT frame: the tools' isocentre when none is given")
        .def(
            "in_ct_frame",
            [](const CtInput &ct, const py::object &file_point) {
                const std::array<double, 3> p = ct.in_ct_frame(numbers<3>(file_point, "file_point"));
                return triple(p.data());
            },
            py::arg("file_point"), "A point of the file's frame (a plan's isocentre, DICOM LPS) in the CT frame.")
        .def(
            "voxel_point",
            [](const CtInput &ct, const py::object &index) {
                const std::array<double, 3> p = ct.voxel_point(numbers<3>(index, "index (i, j, k)"));
                return triple(p.data());
            },
            py::arg("index"), "The CT-frame point at fractional voxel index (i, j, k).")
        .def("__repr__", [](const CtInput &ct) {
            return "<drr.CT shape (nz, ny, nx) = (" + std::to_string(ct.voxels.dims[2]) + ", " +
                   std::to_string(ct.voxels.dims[1]) + ", " + std::to_string(ct.voxels.dims[0]) + "), " +
                   (ct.voxels.kind == ct::VoxelKind::i16 ? "int16 HU" : "float32 mu") + ", setup " +
                   tools::patient_setup_name(ct.setup) + ": " + ct.description + ">";
        });

    context.def(
        "set_ct",
        [](Context &c, const py::object &ct_object, const py::object &isocenter_ct_mm) {
            if (!py::isinstance<CtInput>(ct_object))
                throw py::type_error("ct: a drr.CT (drr.read_ct, drr.phantom_ct, Scene.read_ct), not " + what_it_is(ct_object));
            const CtInput &ct = ct_object.cast<const CtInput &>();
            const std::array<double, 3> iso =
                isocenter_ct_mm.is_none() ? ct.in_ct_frame(ct.voxels.centre_mm()) : numbers<3>(isocenter_ct_mm, "isocenter_ct_mm");
            c.set_volume(ct.volume, iso, ct_object);
        },
        py::arg("ct"), py::arg("isocenter_ct_mm") = py::none(),
        "Sets a drr.CT as the tools set it (drr_set_volume with its voxels, grid and curve; no copy, the CT kept "
        "alive). isocenter_ct_mm: in the CT frame (CT.in_ct_frame turns a file point), None = CT.center_mm.");
}

// `view` as an index of the scene's views; IndexError naming how many it has otherwise.
std::size_t scene_view_index(const Scene &s, py::ssize_t view) {
    if (view < 0 || std::size_t(view) >= s.views.size())
        throw py::index_error("view " + std::to_string(view) + ": the scene has " + std::to_string(s.views.size()) + " view(s)");
    return std::size_t(view);
}

// A METHOD_* the tools know; ValueError otherwise (drr-register would take anything else for light fields).
int32_t checked_method(const py::object &method) {
    const int32_t m = method.cast<int32_t>();
    if (m != DRR_METHOD_SIDDON && m != DRR_METHOD_TRILINEAR && m != DRR_METHOD_LIGHTFIELD)
        throw py::value_error("register_method: METHOD_SIDDON, METHOD_TRILINEAR or METHOD_LIGHTFIELD, not " + std::to_string(m));
    return m;
}

py::tuple slab_fields(const tools::SlabSpec &s) {
    return py::make_tuple(s.focal_mm, s.image_mm, s.value_type, s.file, s.loaded, s.fit_supersample, s.target_psnr_db,
                          s.target_worst_psnr_db, s.target_max_error);
}

// What Context.set_view_output takes, as keyword arguments, for view k's output in the scene.
py::dict output_fields(const Scene &scene, std::size_t k) {
    const drr_view_output o = tools::scene_output(scene, k);
    const auto terms = [](const double *v, int32_t n) {
        py::list out;
        for (int32_t i = 0; i < n; ++i) out.append(v[i]);
        return out;
    };
    const int32_t n = std::max(0, std::min<int32_t>(o.count, DRR_MAX_OUTPUT_TERMS));
    py::dict fields;
    fields["mapping"] = o.mapping;
    fields["coefficients"] = terms(o.coefficients, o.mapping == DRR_MAPPING_POLYNOMIAL ? n : 0);
    fields["table_p"] = terms(o.table_p, o.mapping == DRR_MAPPING_TABLE ? n : 0);
    fields["table_value"] = terms(o.table_value, o.mapping == DRR_MAPPING_TABLE ? n : 0);
    fields["intensity"] = o.intensity != 0;
    fields["intensity_scale"] = o.intensity_scale;
    return fields;
}

py::class_<Scene> bind_scene(py::module_ &m) {
    return py::class_<Scene>(m, "Scene", "A scene file as the host tools read it (common/scene.hpp; docs/tools.md, \"Scene files\").")
        .def(py::init([](const py::object &path) {
                 if (path.is_none()) return tools::default_scene();
                 const std::string file = path_text(path);
                 return reading(file, [&] { return tools::load_scene(file); });
             }),
             py::arg("path"), "Reads the scene file `path`; None: the tools' default scene.")
        .def_property_readonly("directory", [](const Scene &s) { return s.directory; },
                               "the scene file's folder, where its relative paths start")
        .def_property_readonly("ct_path", [](const Scene &s) { return tools::scene_ct_path(s); },
                               "its CT file or series folder; \"\": the embedded default phantom")
        .def_property_readonly("units", [](const Scene &s) { return s.units == tools::Units::hu ? "hu" : "mu"; })
        .def_property_readonly("patient_setup", [](const Scene &s) { return s.patient_setup; },
                               "HFS, FFS, HFP, FFP, or \"\" (a series' own; the room's axes for a MetaImage file)")
        .def_property_readonly("mu_water_per_mm", [](const Scene &s) { return s.mu_water_per_mm; }, "0: the library default")
        .def_property_readonly("air_threshold_hu", [](const Scene &s) { return s.air_threshold_hu; }, "0: the library default")
        .def_property_readonly("calibration",
                               [](const Scene &s) -> py::object {
                                   if (!s.calibration_file.empty()) return py::str(tools::scene_calibration_path(s));
                                   return curve_of(s.calibration);
                               },
                               "its HU-to-mu curve: the CSV file's path, the (n, 2) points given in the scene, or None")
        .def_property_readonly("isocenter_file_mm",
                               [](const Scene &s) -> py::object {
                                   return s.has_isocenter ? py::object(triple(s.isocenter_ct_mm.data())) : py::none();
                               },
                               "its isocentre in the CT file's frame, None: the centre of the volume box")
        .def_property_readonly("views",
                               [](const Scene &s) {
                                   py::list out;
                                   for (const drr_view &v : s.views) out.append(py::cast(v));
                                   return out;
                               },
                               "a list of drr.View")
        .def_property_readonly("radiographs",
                               [](const Scene &s) {
                                   py::list out;
                                   for (std::size_t k = 0; k < s.views.size(); ++k) {
                                       const std::string path = tools::scene_radiograph_path(s, k);
                                       out.append(path.empty() ? py::object(py::none()) : py::object(py::str(path)));
                                   }
                                   return out;
                               },
                               "per view its radiograph file, or None")
        .def_property_readonly("search", [](const Scene &s) { return search_to_python(s.search); }, "a drr.SearchSpace")
        .def_property_readonly("features", [](const Scene &s) { return s.features; }, "FEATURE_* of the methods it uses")
        .def_property_readonly("threads", [](const Scene &s) { return s.threads; })
        .def_property_readonly("trilinear_step_mm", [](const Scene &s) { return s.trilinear_step_mm; })
        .def_property_readonly("_slab", [](const Scene &s) { return slab_fields(s.slab); })
        .def("output",
             [](const Scene &s, py::ssize_t view) { return output_fields(s, scene_view_index(s, view)); },
             py::arg("view"),
             "View `view`'s output as Context.set_view_output's keyword arguments (the line integral when it has none).")
        .def(
            "read_ct",
            [](const Scene &s) { return reading(tools::scene_ct_path(s), [&] { return std::make_unique<CtInput>(tools::load_scene_ct(s)); }); },
            "Its CT (drr.CT), read with its units, setup and calibration curve, as the tools read it.")
        .def(
            "isocenter_ct_mm",
            [](const Scene &s, const CtInput &ct) { return triple(tools::scene_isocenter(s, ct).data()); },
            py::arg("ct"), "Where it puts `ct`'s isocentre, in the CT frame (Context.set_ct takes it).")
        .def(
            "config",
            [](const Scene &s, uint64_t slab_bytes, const py::object &register_method) {
                const drr_config c = register_method.is_none()
                                         ? tools::scene_config(s, slab_bytes)
                                         : tools::register_config(s, checked_method(register_method), slab_bytes);
                py::dict kwargs;
                kwargs["threads"] = c.threads;
                kwargs["views"] = c.max_views;
                kwargs["max_cols"] = c.max_cols;
                kwargs["max_rows"] = c.max_rows;
                kwargs["features"] = c.features;
                kwargs["trilinear_step_mm"] = c.trilinear_step_mm;
                kwargs["slab_buffer_bytes"] = c.slab_buffer_bytes;
                kwargs["histogram_bins"] = c.histogram_bins;
                kwargs["calibration"] = c.calibration != 0;
                return kwargs;
            },
            py::arg("slab_bytes") = 0, py::arg("register_method") = py::none(),
            "The tools' configuration for the scene (its views, largest detector, methods, threads), as drr.Context's "
            "keyword arguments; slab_bytes: per view, when it loads its slabs into the context. register_method: "
            "METHOD_*: drr-register's instead, for registering with that method (its feature and FEATURE_REGISTRATION, "
            "histogram bins for mutual information).")
        .def("slab_path",
             [](const Scene &s, py::ssize_t view) { return tools::scene_slab_path(s, int(scene_view_index(s, view))); },
             py::arg("view"),
             "Where drr-slab writes view `view`'s slab.")
        .def("json", &tools::scene_json, "The scene as a scene file holds it.")
        .def("__repr__", [](const Scene &s) {
            const std::string ct = tools::scene_ct_path(s);
            return "<drr.Scene " + std::to_string(s.views.size()) + " view(s), CT " + (ct.empty() ? "the embedded phantom" : ct) +
                   (s.directory.empty() ? std::string() : ", from " + s.directory) + ">";
        });
}

}  // namespace

[[noreturn]] void raise_file_error(const std::string &message, const std::string &path) {
    const py::object error = types_module().attr("FileError");
    const py::object raised = error(message, path);
    PyErr_SetObject(error.ptr(), raised.ptr());
    throw py::error_already_set();
}

std::string path_text(const py::object &path) { return py::str(py::module_::import("os").attr("fspath")(path)); }

void bind_readers(py::module_ &m, py::class_<Context> &context) {
    bind_ct(m, context);
    py::class_<Scene> scene = bind_scene(m);
    bind_radiographs(m, scene);
    m.def(
        "read_calibration_curve",
        [](const py::object &path) {
            const std::string csv = path_text(path);
            return curve_of(read_curve_file(csv));
        },
        py::arg("path"), "A HU-to-mu curve from a CSV file (docs/tools.md), checked: an (n, 2) array of (hu, mu_per_mm).");
}

}  // namespace drr::python
