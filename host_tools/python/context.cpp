// SPDX-License-Identifier: Apache-2.0
// drr._drr.Context: a drr.h context that owns its memory; the volume, the views, their outputs,
// rendering. The voxels stay the caller's array, borrowed as they lie (no copy) and kept alive.
#include <algorithm>
#include <climits>
#include <cstring>
#include <stdexcept>

#include "binding.hpp"
#include "phantom/ct_volume.hpp"

namespace drr::python {
namespace {

std::unique_ptr<Context> make_context(int32_t threads, int32_t views, int32_t max_cols, int32_t max_rows,
                                      const py::object &features, double trilinear_step_mm, uint64_t slab_buffer_bytes,
                                      int32_t histogram_bins, bool calibration) {
    const uint32_t wanted = features.is_none() ? drr_compiled_features() : features.cast<uint32_t>();
    drr_config config = tools::make_config(threads, views, max_cols, max_rows, wanted, trilinear_step_mm);
    config.slab_buffer_bytes = slab_buffer_bytes;
    config.histogram_bins = histogram_bins;
    config.calibration = calibration ? 1 : 0;
    return std::make_unique<Context>(config);
}

void set_volume(Context &c, const py::object &voxels, const py::object &spacing_mm, const py::object &origin_mm,
                const py::object &direction, const py::object &isocenter_ct_mm, double mu_water_per_mm,
                double air_threshold_hu, const py::object &calibration,
                const std::string &order) {
    if (!py::isinstance<py::array>(voxels))
        throw py::type_error("voxels: a 3-D NumPy array of int16 (HU) or float32 (mu per mm), not " + what_it_is(voxels));
    const py::array a = py::reinterpret_borrow<py::array>(voxels);
    drr_volume volume;
    std::memset(&volume, 0, sizeof volume);
    volume.struct_size = sizeof volume;
    if (py::isinstance<py::array_t<int16_t>>(a))
        volume.voxel_type = DRR_VOXEL_I16_HU;
    else if (py::isinstance<py::array_t<float>>(a))
        volume.voxel_type = DRR_VOXEL_F32_MU;
    else
        throw py::type_error("voxels: int16 (HU) or float32 (mu per mm) in the native byte order, not " + what_it_is(a));
    if (a.ndim() != 3) throw py::value_error("voxels: a 3-D array, not " + std::to_string(a.ndim()) + "-D");
    // The library reads i (x) fastest, then j, then k: a C-ordered (nz, ny, nx) array or a
    // Fortran-ordered (nx, ny, nz) one lies so in memory.
    const bool zyx = order == "zyx";
    if (!zyx && order != "xyz")
        throw py::value_error("order: \"zyx\" (C order, shape (nz, ny, nx)) or \"xyz\" (Fortran order, shape (nx, ny, nz))");
    if (!(a.flags() & (zyx ? py::array::c_style : py::array::f_style)))
        throw py::value_error(std::string("voxels: ") + (zyx ? "C" : "Fortran") + "-contiguous for order \"" + order +
                              "\" (the voxels are borrowed, never copied: np.ascontiguousarray or np.asfortranarray "
                              "makes such a copy)");
    for (int d = 0; d < 3; ++d) {
        const py::ssize_t n = a.shape(zyx ? 2 - d : d);
        if (n > INT32_MAX) throw py::value_error("voxels: more than 2^31 - 1 along an axis");
        volume.dims[d] = int32_t(n);
    }
    const std::array<double, 3> spacing = numbers<3>(spacing_mm, "spacing_mm (along i, j, k)");
    const std::array<double, 3> origin = numbers<3>(origin_mm, "origin_mm");
    set_numbers(volume.spacing_mm, spacing);
    set_numbers(volume.origin_mm, origin);
    if (!direction.is_none()) {
        if (!py::isinstance<py::sequence>(direction) || py::len(direction) != 3)
            throw py::value_error("direction: 3 rows of 3 numbers, the columns the voxel axes i, j, k");
        const py::sequence rows = py::reinterpret_borrow<py::sequence>(direction);
        for (int r = 0; r < 3; ++r) set_numbers(volume.direction + 3 * r, numbers<3>(rows[r], "direction row"));
    }
    volume.voxels = a.data();
    volume.mu_water_per_mm = mu_water_per_mm;
    volume.air_threshold_hu = air_threshold_hu;
    std::vector<drr_calibration_point> curve;
    if (!calibration.is_none()) {
        curve = calibration_from(calibration);
        curve.reserve(1);  // a curve given without points is refused by the library, not taken for none
        volume.calibration = curve.data();
        volume.calibration_points = int32_t(std::min<std::size_t>(curve.size(), INT32_MAX));
    }
    // The host tools' default isocentre: the centre of the volume box (ct::Volume::centre_mm, no
    // voxels needed), with drr_volume's all-zero direction read as the identity.
    std::array<double, 3> iso{};
    if (isocenter_ct_mm.is_none()) {
        ct::Volume box;
        for (int k = 0; k < 3; ++k) box.dims[std::size_t(k)] = volume.dims[k];
        box.spacing_mm = spacing;
        box.origin_mm = origin;
        if (std::any_of(volume.direction, volume.direction + 9, [](double x) { return x != 0.0; }))
            std::copy(volume.direction, volume.direction + 9, box.direction.begin());
        iso = box.centre_mm();
    } else {
        iso = numbers<3>(isocenter_ct_mm, "isocenter_ct_mm");
    }
    c.set_volume(volume, iso, a);
}

std::vector<double> number_list(py::handle values) {
    std::vector<double> out;
    for (py::handle v : values) out.push_back(v.cast<double>());
    return out;
}

void set_view_output(Context &c, int32_t index, int32_t mapping, const py::object &coefficients,
                     const py::object &table_p, const py::object &table_value, bool intensity, double intensity_scale) {
    const std::vector<double> coefficient = number_list(coefficients), p = number_list(table_p),
                              value = number_list(table_value);
    if (p.size() != value.size()) throw py::value_error("table_p and table_value: as many points each");
    drr_view_output output;
    std::memset(&output, 0, sizeof output);
    output.struct_size = sizeof output;
    output.mapping = mapping;
    // The count the mapping reads; numbers a mapping does not use make a count the library refuses.
    const std::size_t count = mapping == DRR_MAPPING_POLYNOMIAL ? coefficient.size()
                              : mapping == DRR_MAPPING_TABLE    ? p.size()
                                                                : coefficient.size() + p.size();
    output.count = int32_t(std::min<std::size_t>(count, INT32_MAX));
    const auto copy = [](const std::vector<double> &from, double *to) {
        std::copy_n(from.begin(), std::min<std::size_t>(from.size(), DRR_MAX_OUTPUT_TERMS), to);
    };
    copy(coefficient, output.coefficients);
    copy(p, output.table_p);
    copy(value, output.table_value);
    output.intensity = intensity ? 1 : 0;
    output.intensity_scale = intensity_scale;
    c.exclusive([&] { c.session.set_view_output(index, output); });
}

py::object render(Context &c, int32_t view, const py::object &pose, int32_t method, const py::object &out) {
    const drr_pose p = pose_from(pose);
    for (;;) {  // again when another thread set the view between sizing the image and rendering
        const Context::Shape shape = c.view_shape(view);
        py::object image;
        float none = 0.0f, *pixels = &none;  // out of range or never set: the library refuses it, with its status
        std::size_t count = 0;
        if (shape) {
            py::array_t<float> sized = output_array<float>(out, {shape->first, shape->second}, "out");
            pixels = sized.mutable_data();
            count = std::size_t(sized.size());
            image = std::move(sized);
        }
        bool resized = false;
        const drr_status status = c.exclusive([&] {
            resized = c.view_shape(view) != shape;
            return resized ? DRR_OK : drr_render(c.get(), view, method, &p, pixels, count);
        });
        if (resized) continue;
        check(status, "drr_render");
        if (!shape) throw std::logic_error("drr_render took a view that was never set");
        return image;
    }
}

}  // namespace

py::class_<Context> bind_context(py::module_ &m) {
    py::class_<Context> context(
        m, "Context",
        "A drr.h context (drr_context_init) in 64-byte aligned memory it owns, bound to the thread that made it.\n"
        "The calls that render (render, slab_render_slice, register) must come from the bound thread, else "
        "DrrError ERR_THREAD: a Python thread calls bind_thread() first, and drr.release_thread() before it ends. "
        "Calls on one context run one at a time (a lock; the GIL is released while the library works).");
    context
        .def(py::init(&make_context), py::arg("threads") = 2, py::arg("views") = 1, py::arg("max_cols") = 512,
             py::arg("max_rows") = 512, py::arg("features") = py::none(), py::arg("trilinear_step_mm") = 0.0,
             py::arg("slab_buffer_bytes") = 0, py::arg("histogram_bins") = 0, py::arg("calibration") = false,
             "A context for `views` imagers of up to max_cols x max_rows pixels (drr_config). features: FEATURE_* "
             "bits, None = every compiled feature (registration reserves about four image planes per view). "
             "slab_buffer_bytes: per view, for load_slab (0: slabs are only attached). histogram_bins: for "
             "MEASURE_MUTUAL_INFORMATION. calibration: room for a calibration curve (256 KiB).")
        .def_property_readonly("bytes", [](const Context &c) { return c.session.context_bytes(); },
                               "context memory, drr_context_size()")
        .def_property_readonly("threads", [](const Context &c) { return c.session.config().threads; })
        .def_property_readonly("max_views", [](const Context &c) { return c.session.config().max_views; })
        .def_property_readonly("max_cols", [](const Context &c) { return c.session.config().max_cols; })
        .def_property_readonly("max_rows", [](const Context &c) { return c.session.config().max_rows; })
        .def_property_readonly("features", [](const Context &c) { return c.session.config().features; })
        .def(
            "bind_thread",
            [](Context &c) { check(c.exclusive([&] { return drr_context_bind_thread(c.get()); }), "drr_context_bind_thread"); },
            "Binds the context to the calling thread (drr_context_bind_thread).")
        .def("set_volume", &set_volume, py::arg("voxels"), py::arg("spacing_mm"), py::arg("origin_mm") = py::make_tuple(0, 0, 0),
             py::arg("direction") = py::none(), py::arg("isocenter_ct_mm") = py::none(), py::arg("mu_water_per_mm") = 0.0,
             py::arg("air_threshold_hu") = 0.0, py::arg("calibration") = py::none(), py::arg("order") = "zyx",
             "Sets the CT (drr_set_volume). voxels: int16 HU or float32 mu per mm; order \"zyx\": a C-contiguous "
             "array of shape (nz, ny, nx), \"xyz\": a Fortran-contiguous one of shape (nx, ny, nz). Borrowed "
             "without a copy and kept alive by the context: change it only before another set_volume. "
             "spacing_mm, origin_mm: along i, j, k (x, y, z), whatever the order; direction: 3x3 row-major, its "
             "columns the voxel axes (None: identity); isocenter_ct_mm: None = the centre of the volume box; "
             "calibration: (hu, mu_per_mm) points, read now.")
        .def(
            "set_view", [](Context &c, int32_t index, const drr_view &view) { c.set_view(index, view); },
            py::arg("index"), py::arg("view"), "Sets view `index` (drr_set_view).")
        .def(
            "set_view",
            [](Context &c, int32_t index, const py::object &source_mm, const py::object &detector_center_mm,
               const py::object &detector_u, const py::object &detector_v, const py::object &pixel_mm, int32_t cols,
               int32_t rows) {
                c.set_view(index, make_view(source_mm, detector_center_mm, detector_u, detector_v, pixel_mm, cols, rows));
            },
            py::arg("index"), py::arg("source_mm"), py::arg("detector_center_mm"), py::arg("detector_u"),
            py::arg("detector_v"), py::arg("pixel_mm"), py::arg("cols"), py::arg("rows"),
            "Sets view `index` from its fields (as drr.View takes them).")
        .def(
            "view",
            [](Context &c, int32_t index) -> py::object {
                if (!c.view_shape(index)) return py::none();
                return py::cast(c.exclusive([&] { return c.session.view(index); }));
            },
            py::arg("index"), "View `index` as set, or None.")
        .def("set_view_output", &set_view_output, py::arg("index"), py::arg("mapping") = DRR_MAPPING_NONE,
             py::arg("coefficients") = py::tuple(), py::arg("table_p") = py::tuple(), py::arg("table_value") = py::tuple(),
             py::arg("intensity") = false, py::arg("intensity_scale") = 0.0,
             "What view `index`'s pixels hold (drr_set_view_output): MAPPING_POLYNOMIAL with coefficients c1.. "
             "(c1 p + c2 p^2 + ...), MAPPING_TABLE with table_p and table_value, and with intensity "
             "intensity_scale * exp(-value).")
        .def("render", &render, py::arg("view"), py::arg("pose"), py::arg("method") = DRR_METHOD_SIDDON,
             py::arg("out") = py::none(),
             "The DRR of `view` with the CT at `pose` (drr_render): into `out` (float32, C-contiguous, shape (rows, "
             "cols)), returned, or into a new array. No copy and no per-pixel work here: the library writes the "
             "array, with the GIL released.")
        .def(
            "ct_fingerprint",
            [](Context &c) {
                uint64_t fingerprint = 0;
                check(c.exclusive([&] { return drr_ct_fingerprint(c.get(), &fingerprint); }), "drr_ct_fingerprint");
                return fingerprint;
            },
            "drr_ct_fingerprint(): what a slab records of the CT it was built for.");
    return context;
}

}  // namespace drr::python
