// SPDX-License-Identifier: Apache-2.0
// drr.Radiograph: radiographs read as drr-register reads them (common/radiograph_input: TIFF, or
// DICOM RT Image, DX and CR with their pixels turned so that more attenuation is larger;
// common/radiograph_view: the view a DICOM file states; common/scene_radiographs: a scene's
// radiographs with their views checked against the scene's).
#include <optional>
#include <stdexcept>

#include "binding.hpp"
#include "common/scene_radiographs.hpp"

namespace drr::python {
namespace {

struct RadiographRead {
    tools::Radiograph image;
    std::optional<drr_view> view;         // the view to register with: the file's, or the scene's it was checked against
    std::optional<drr_view> file_view;    // what the DICOM file states (with what it lacks from the scene's)
    std::vector<std::string> from_scene;  // what of the view the scene gave ("Gantry Angle ...: the scene's 90 degrees")
    std::vector<std::string> notes;       // what the reader changed (an image plane moved)
    std::string view_problem;             // why a DICOM file gives no view alone ("" when it gives one)
};

tools::RadiographMeaning meaning_of(const std::string &kind) { return tools::radiograph_meaning_from_name(kind); }

std::unique_ptr<RadiographRead> read_radiograph(const py::object &path, const std::string &kind,
                                                const py::object &scene_view_object) {
    std::optional<drr_view> scene_view;
    if (!scene_view_object.is_none()) {
        if (!py::isinstance<drr_view>(scene_view_object))
            throw py::type_error("scene_view: a drr.View, not " + what_it_is(scene_view_object));
        scene_view = scene_view_object.cast<drr_view>();
    }
    const std::string file = path_text(path);
    const tools::RadiographMeaning meaning = meaning_of(kind);
    auto read = std::make_unique<RadiographRead>();
    read->image = reading(file, [&] { return tools::load_radiograph(file, meaning); });
    if (!read->image.dicom) return read;
    try {
        tools::RadiographView view = tools::view_of_radiograph(*read->image.dicom, scene_view ? &*scene_view : nullptr);
        read->view = read->file_view = view.view;
        read->from_scene = std::move(view.from_scene);
        read->notes = std::move(view.notes);
    } catch (const std::invalid_argument &e) {
        // With the scene's view to fill in what the file lacks, what is left is the file's fault
        // (RT Image Plane NON_NORMAL, say). Without it, the file may just need the scene.
        if (scene_view) raise_file_error(e.what(), file);
        read->view_problem = e.what();
    }
    return read;
}

py::list scene_radiographs(const tools::Scene &scene, const py::object &paths, const std::string &kind,
                           bool views_from_files, double tolerance_mm) {
    std::vector<std::string> files;
    if (py::isinstance<py::str>(paths) || py::hasattr(paths, "__fspath__"))
        files.push_back(path_text(paths));  // one path, not a sequence of its characters
    else if (!paths.is_none())
        for (py::handle p : paths) files.push_back(path_text(py::reinterpret_borrow<py::object>(p)));
    tools::Scene copy = scene;  // the tools' reader may replace its views; the Scene stays as read
    std::vector<tools::SceneRadiograph> read = reading(scene.directory, [&] {
        return tools::load_scene_radiographs(copy, files, meaning_of(kind), views_from_files, tolerance_mm);
    });
    py::list out;
    for (std::size_t k = 0; k < read.size(); ++k) {
        auto r = std::make_unique<RadiographRead>();
        r->image = std::move(read[k].image);
        r->view = copy.views[k];
        if (r->image.dicom) r->file_view = read[k].view.view;
        r->from_scene = std::move(read[k].view.from_scene);
        r->notes = std::move(read[k].view.notes);
        out.append(py::cast(std::move(r)));
    }
    return out;
}

py::list strings(const std::vector<std::string> &values) {
    py::list out;
    for (const std::string &v : values) out.append(v);
    return out;
}

}  // namespace

void bind_radiographs(py::module_ &m, py::class_<tools::Scene> &scene) {
    py::class_<RadiographRead>(
        m, "Radiograph",
        "A radiograph as drr-register reads it: its pixels as the registration takes them (larger = more "
        "attenuation) and, from a DICOM file, the view it was taken from. Made by drr.read_radiograph and "
        "Scene.read_radiographs.")
        .def(py::init(&read_radiograph), py::arg("path"), py::arg("kind") = "auto", py::arg("scene_view") = py::none(),
             "drr.read_radiograph's reader (see there).")
        .def_property_readonly(
            "pixels",
            [](py::object self) {
                const tools::Radiograph &r = self.cast<RadiographRead &>().image;
                return py::array_t<float>({py::ssize_t(r.rows), py::ssize_t(r.cols)}, r.pixels.data(), self);
            },
            "float32 (rows, cols), row 0 first, C order: what Context.register takes (no copy)")
        .def_property_readonly("path", [](const RadiographRead &r) { return r.image.path; })
        .def_property_readonly("kind", [](const RadiographRead &r) {
            return r.image.dicom ? io::radiograph_kind_name(r.image.dicom->kind) : "TIFF";
        }, "\"RT Image\", \"DX\", \"CR\" or \"TIFF\"")
        .def_property_readonly("meaning", [](const RadiographRead &r) { return r.image.meaning; },
                               "how its pixels were read (\"LOG, sign -1: the values as they are\", ...)")
        .def_property_readonly("view", [](const RadiographRead &r) -> py::object {
            return r.view ? py::cast(*r.view) : py::none();
        }, "the drr.View to register it with. From read_radiograph: the DICOM file's (what it lacks from "
           "scene_view), None for a TIFF or a file that needs a scene view (view_problem says why). From "
           "Scene.read_radiographs: the scene's view it was checked against, or with views_from_files the file's "
           "(give those to Scene.context(views=...))")
        .def_property_readonly("file_view", [](const RadiographRead &r) -> py::object {
            return r.file_view ? py::cast(*r.file_view) : py::none();
        }, "the view the DICOM file states (what it lacks from the scene's), even where the scene's is used; "
           "None for a TIFF")
        .def_property_readonly("from_scene", [](const RadiographRead &r) { return strings(r.from_scene); },
                               "what of the view came from the scene's, attribute by attribute")
        .def_property_readonly("notes", [](const RadiographRead &r) { return strings(r.notes); },
                               "what the reader changed, e.g. an image plane at the isocentre moved along the rays")
        .def_property_readonly("view_problem", [](const RadiographRead &r) { return r.view_problem; },
                               "why the file gives no view alone (the attribute missing); \"\" when it gives one")
        .def_property_readonly("patient_position", [](const RadiographRead &r) {
            return r.image.dicom ? r.image.dicom->patient_position : std::string();
        }, "Patient Position (0018,5100); \"\" for a TIFF or when absent")
        .def_property_readonly("frame_of_reference", [](const RadiographRead &r) {
            return r.image.dicom ? r.image.dicom->frame_of_reference : std::string();
        }, "Frame of Reference UID (0020,0052): the CT's when both were taken in one frame")
        .def("__repr__", [](const RadiographRead &r) {
            return "<drr.Radiograph " + std::string(r.image.dicom ? io::radiograph_kind_name(r.image.dicom->kind) : "TIFF") +
                   ", pixels (rows, cols) = (" + std::to_string(r.image.rows) + ", " + std::to_string(r.image.cols) +
                   "): " + r.image.path + ">";
        });

    scene.def("read_radiographs", &scene_radiographs, py::arg("paths") = py::none(), py::arg("kind") = "auto",
              py::arg("views_from_files") = false, py::arg("tolerance_mm") = tools::default_geometry_tolerance_mm,
              "The radiographs of views 0 .. n-1 as drr-register reads them (a list of drr.Radiograph): `paths` (a "
              "path or a list), or where they end the scene's radiograph entries. A DICOM file's view is checked against the scene's "
              "(the same size, the rays through the centre and corners within tolerance_mm at the isocentre; a "
              "mismatch is a ValueError naming the attribute that explains it); views_from_files: the files' views "
              "replace the scene's instead (Radiograph.view). kind: \"auto\" (the file says what its pixels hold), "
              "\"line-integral\" or \"intensity\".");
}

}  // namespace drr::python
