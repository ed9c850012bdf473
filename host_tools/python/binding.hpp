// SPDX-License-Identifier: Apache-2.0
#pragma once
// What the files of the module drr._drr share: the context as Python holds it, Python values
// turned into drr.h's structs, and the buffers of Python objects. The binding calls drr.h alone;
// every failing status raises drr.DrrError (drr_module.cpp translates drr::tools::DrrError).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/scene.hpp"
#include "common/session.hpp"
#include "drr/drr.h"
#include "io/file_error.hpp"

namespace drr::python {

namespace py = pybind11;
using tools::check;

// "(rows, cols)": a shape for messages; "an array of float64", "a list": what a value is.
std::string shape_text(const std::vector<py::ssize_t> &shape);
std::string what_it_is(py::handle value);

// N numbers from a sequence of N (a tuple, a list, a NumPy array); ValueError naming `what` otherwise.
template <std::size_t N>
std::array<double, N> numbers(py::handle value, const char *what) {
    if (!py::isinstance<py::sequence>(value) || py::len(value) != N)
        throw py::value_error(std::string(what) + ": " + std::to_string(N) + " numbers");
    const py::sequence items = py::reinterpret_borrow<py::sequence>(value);
    std::array<double, N> out{};
    for (std::size_t k = 0; k < N; ++k) {
        const py::object item = items[k];
        if (!py::isinstance<py::float_>(item) && !py::isinstance<py::int_>(item) && !PyNumber_Check(item.ptr()))
            throw py::type_error(std::string(what) + ": " + std::to_string(N) + " numbers, not " + what_it_is(item));
        out[k] = item.cast<double>();
    }
    return out;
}

// Copies numbers into a drr.h struct's array.
template <std::size_t N>
void set_numbers(double *to, const std::array<double, N> &from) {
    std::copy(from.begin(), from.end(), to);
}

// Three doubles of a drr.h struct as a tuple.
inline py::tuple triple(const double *v) { return py::make_tuple(v[0], v[1], v[2]); }
// Six (a pose's parameters, a search bound, a firmness per parameter).
inline py::tuple six(const double *v) { return py::make_tuple(v[0], v[1], v[2], v[3], v[4], v[5]); }

// A pose from six numbers (rx, ry, rz in degrees, tx, ty, tz in mm): a drr.Pose or any 6-sequence.
drr_pose pose_from(py::handle value);
// A search space from (lo, hi), two 6-sequences (a drr.SearchSpace), and back.
drr_search_space search_from(py::handle value);
py::object search_to_python(const drr_search_space &search);
// A view from its fields; pixel_mm one number (square pixels) or (along u, along v). The library
// checks the geometry when the view is set.
drr_view make_view(const py::object &source_mm, const py::object &detector_center_mm, const py::object &detector_u,
                   const py::object &detector_v, const py::object &pixel_mm, int32_t cols, int32_t rows);
// A calibration curve from (hu, mu_per_mm) pairs (a list of pairs, an (n, 2) array); the library checks it.
std::vector<drr_calibration_point> calibration_from(py::handle points);

// The drr._types module (pure Python): DrrError, FileError, Pose, SearchSpace.
py::module_ types_module();

// Raises drr.FileError(message, filename): a file the readers cannot read, or one whose content
// they refuse (the message names the file and the key or tag at fault).
[[noreturn]] void raise_file_error(const std::string &message, const std::string &path);

// Runs one of the tools' readers without the GIL (a DICOM series takes a while; other Python
// threads run meanwhile), its file errors raised as drr.FileError: io::FileError naming its file,
// any other std::runtime_error (a scene file's bad key) naming `path`. Argument errors
// (std::invalid_argument: an unknown setup name, a bad curve, a mismatched view) stay ValueError.
// `read` must not touch Python objects. The GIL is taken back before an error is raised.
template <typename Read>
auto reading(const std::string &path, Read &&read) {
    try {
        py::gil_scoped_release unlocked;
        return read();
    } catch (const io::FileError &e) {
        raise_file_error(e.what(), e.path());
    } catch (const tools::DrrError &) {
        throw;
    } catch (const std::invalid_argument &) {
        throw;
    } catch (const std::runtime_error &e) {
        raise_file_error(e.what(), path);
    }
}

// A path given as str or os.PathLike, as a string.
std::string path_text(const py::object &path);

// The contiguous bytes of a Python object that exports a buffer (bytes, bytearray, a NumPy array,
// numpy.memmap, mmap.mmap): no copy. While it lives the object is exported, so an mmap cannot be
// closed and a bytearray cannot be resized under the library. Made and destroyed with the GIL held.
class Buffer {
public:
    Buffer(py::handle object, bool writable, const char *what);
    Buffer(const Buffer &) = delete;
    Buffer &operator=(const Buffer &) = delete;
    ~Buffer() { PyBuffer_Release(&view_); }
    void *data() const { return view_.buf; }
    std::size_t size() const { return std::size_t(view_.len); }

private:
    Py_buffer view_{};
};


// `value` as a NumPy array the library reads (or, `writable`, writes) as Ts: of that dtype in the
// native byte order, C-contiguous, aligned for T and, unless `shape` is null, of that shape. The
// binding copies nothing and the library cannot check lengths: anything else is a ValueError.
template <typename T>
py::array_t<T> checked_array(py::handle value, const std::vector<py::ssize_t> *shape, bool writable, const char *what) {
    const std::string name(what);
    if (!py::isinstance<py::array_t<T>>(value))
        throw py::value_error(name + ": a NumPy array of " + std::string(py::str(py::dtype::of<T>())) + ", not " +
                              what_it_is(value));
    const py::array_t<T> a = py::reinterpret_borrow<py::array_t<T>>(value);
    if (!(a.flags() & py::array::c_style) || !(a.flags() & py::detail::npy_api::NPY_ARRAY_ALIGNED_))
        throw py::value_error(name + ": a C-contiguous, aligned array (the binding does not copy)");
    if (writable && !a.writeable()) throw py::value_error(name + ": a writeable array");
    const std::vector<py::ssize_t> has(a.shape(), a.shape() + a.ndim());
    if (shape != nullptr && has != *shape)
        throw py::value_error(name + ": shape " + shape_text(*shape) + " expected, not " + shape_text(has));
    return a;
}

// What a call writes into: `out` when it passes checked_array(), or a new array of `shape` when it is None.
template <typename T>
py::array_t<T> output_array(py::handle out, const std::vector<py::ssize_t> &shape, const char *what) {
    return out.is_none() ? py::array_t<T>(shape) : checked_array<T>(out, &shape, true, what);
}

// A context as Python holds it: the host tools' Session (the aligned memory it owns, the views
// set) and the Python objects the library borrows from, kept alive as long as it does.
class Context {
public:
    explicit Context(const drr_config &config);

    // Runs `call` without the GIL, one call on this context at a time. Why the lock: with the GIL
    // released a second Python thread could reach the context mid-render (drr.h: one thread at a
    // time) and, worse, replace the volume whose voxels the render reads. A call never holds the GIL
    // while it waits for the lock, so taking the GIL back under the lock cannot deadlock.
    template <typename Call>
    auto exclusive(Call &&call) {
        py::gil_scoped_release unlocked;
        std::lock_guard<std::mutex> lock(mutex_);
        return call();
    }
    drr_context *get() const { return session.context(); }

    // Pixels (rows, cols) of view `index`, or nothing when it is out of range or was never set
    // (the library then says which, with its status). Read without the lock: a caller that sized
    // an array by it checks again under the lock (another thread may have set the view since), as
    // the library reads as many pixels as the view it holds has.
    using Shape = std::optional<std::pair<int32_t, int32_t>>;
    Shape view_shape(int index) const;
    void set_view(int32_t index, const drr_view &view);  // drr_set_view(), and the shape recorded
    // drr_set_volume(), and `owner` (the array or drr.CT whose memory `volume` points into) kept
    // alive in place of the one before.
    void set_volume(const drr_volume &volume, const std::array<double, 3> &isocenter_ct_mm, const py::object &owner);

    tools::Session session;
    py::object volume;                            // the array whose voxels the context borrows
    std::vector<std::unique_ptr<Buffer>> slabs;  // per view, the borrowed slab's buffer
private:
    std::mutex mutex_;
    std::unique_ptr<std::atomic<uint64_t>[]> shapes_;  // per view rows << 32 | cols, 0 when never set
};

// The parts of the module, each in its own file.
void bind_views(py::module_ &m);                                   // views.cpp
py::class_<Context> bind_context(py::module_ &m);                  // context.cpp
void bind_slabs(py::module_ &m, py::class_<Context> &context);     // slabs.cpp
void bind_register(py::class_<Context> &context);                  // register.cpp
void bind_readers(py::module_ &m, py::class_<Context> &context);   // readers.cpp
void bind_couch(py::module_ &m);                                   // couch.cpp
void bind_radiographs(py::module_ &m, py::class_<tools::Scene> &scene);  // radiographs.cpp

}  // namespace drr::python
