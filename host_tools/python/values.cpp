// SPDX-License-Identifier: Apache-2.0
// Python values as drr.h's structs, and the buffers of Python objects (binding.hpp).
#include "binding.hpp"

namespace drr::python {

drr_pose pose_from(py::handle value) {
    const std::array<double, 6> p = numbers<6>(value, "pose (rx_deg, ry_deg, rz_deg, tx_mm, ty_mm, tz_mm)");
    return drr_pose{p[0], p[1], p[2], p[3], p[4], p[5]};
}

drr_search_space search_from(py::handle value) {
    if (!py::isinstance<py::sequence>(value) || py::len(value) != 2)
        throw py::value_error("search space: (lo, hi), six numbers each (a drr.SearchSpace)");
    const py::sequence bounds = py::reinterpret_borrow<py::sequence>(value);
    const std::array<double, 6> lo = numbers<6>(bounds[0], "search space lo"), hi = numbers<6>(bounds[1], "search space hi");
    drr_search_space s;
    for (std::size_t k = 0; k < 6; ++k) {
        s.lo[k] = lo[k];
        s.hi[k] = hi[k];
    }
    return s;
}

std::vector<drr_calibration_point> calibration_from(py::handle points) {
    std::vector<drr_calibration_point> curve;
    for (py::handle point : points) {
        const std::array<double, 2> p = numbers<2>(point, "calibration point (hu, mu_per_mm)");
        curve.push_back({p[0], p[1]});
    }
    return curve;
}

py::object search_to_python(const drr_search_space &s) {
    return types_module().attr("SearchSpace")(six(s.lo), six(s.hi));
}

py::module_ types_module() { return py::module_::import("drr._types"); }

Buffer::Buffer(py::handle object, bool writable, const char *what) {
    // PyBUF_SIMPLE: the exporter hands over one contiguous block or refuses (BufferError).
    if (PyObject_GetBuffer(object.ptr(), &view_, writable ? PyBUF_WRITABLE : PyBUF_SIMPLE) != 0) {
        PyErr_Clear();
        throw py::type_error(std::string(what) + ": an object with one contiguous" + (writable ? " writeable" : "") +
                             " buffer (bytes, bytearray, a NumPy array, numpy.memmap, mmap.mmap), not " +
                             what_it_is(object));
    }
}

std::string shape_text(const std::vector<py::ssize_t> &shape) {
    std::string text = "(";
    for (std::size_t k = 0; k < shape.size(); ++k) text += (k ? ", " : "") + std::to_string(shape[k]);
    return text + (shape.size() == 1 ? ",)" : ")");
}

std::string what_it_is(py::handle value) {
    if (py::isinstance<py::array>(value))
        return "an array of " + std::string(py::str(py::reinterpret_borrow<py::array>(value).dtype()));
    return std::string(py::str(py::type::handle_of(value).attr("__name__")));
}

Context::Context(const drr_config &config)
    : session(config), slabs(std::size_t(config.max_views)), shapes_(new std::atomic<uint64_t>[std::size_t(config.max_views)]) {
    for (int32_t v = 0; v < config.max_views; ++v) shapes_[std::size_t(v)].store(0);
}

Context::Shape Context::view_shape(int index) const {
    if (index < 0 || index >= session.config().max_views) return std::nullopt;
    const uint64_t shape = shapes_[std::size_t(index)].load();
    if (shape == 0) return std::nullopt;
    return std::make_pair(int32_t(shape >> 32), int32_t(shape & 0xffffffffu));
}

void Context::set_view(int32_t index, const drr_view &view) {
    exclusive([&] {
        session.set_view(index, view);
        shapes_[std::size_t(index)].store(uint64_t(uint32_t(view.rows)) << 32 | uint32_t(view.cols));
    });
}

void Context::set_volume(const drr_volume &v, const std::array<double, 3> &isocenter_ct_mm, const py::object &owner) {
    exclusive([&] {
        session.set_volume(v, isocenter_ct_mm.data());
        py::gil_scoped_acquire with_gil;  // under the lock: no render sees the library's voxels unowned
        volume = owner;
    });
}

}  // namespace drr::python
