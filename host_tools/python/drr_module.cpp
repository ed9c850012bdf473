// SPDX-License-Identifier: Apache-2.0
// drr._drr: the C API (drr.h) for Python, through drr.h alone, linked with the static library this
// build makes with the project's flags, so that its images are bitwise those of the C calls. The
// package around it (drr/__init__.py) adds the dataclasses and the helpers written in Python.
#include <cstring>
#include <string>

#include "binding.hpp"

namespace drr::python {
namespace {

// drr.DrrError(status, name, call), the one exception of every status that is not DRR_OK.
void raise_drr_error(drr_status status, const std::string &call) {
    const std::string text = drr_status_string(status);
    const py::object error = types_module().attr("DrrError");
    const py::object raised = error(status, text.substr(0, text.find(':')), call, text);
    PyErr_SetObject(error.ptr(), raised.ptr());
}

void bind_constants(py::module_ &m) {
    // drr.h's macros with the DRR_ prefix dropped: drr.FEATURE_SIDDON, drr.ERR_THREAD, ...
#define DRR_CONSTANT(name) m.attr(#name) = DRR_##name
    DRR_CONSTANT(VERSION_MAJOR);
    DRR_CONSTANT(VERSION_MINOR);
    DRR_CONSTANT(VERSION_PATCH);
    DRR_CONSTANT(VERSION_NUMBER);
    DRR_CONSTANT(CONTEXT_ALIGNMENT);
    DRR_CONSTANT(MAX_THREADS);
    DRR_CONSTANT(MAX_VIEWS);
    DRR_CONSTANT(MAX_DETECTOR_PIXELS);
    DRR_CONSTANT(MAX_CALIBRATION_POINTS);
    DRR_CONSTANT(MAX_OUTPUT_TERMS);
    DRR_CONSTANT(OK);
    DRR_CONSTANT(ERR_ARGUMENT);
    DRR_CONSTANT(ERR_MEMORY);
    DRR_CONSTANT(ERR_ALIGNMENT);
    DRR_CONSTANT(ERR_STATE);
    DRR_CONSTANT(ERR_RANGE);
    DRR_CONSTANT(ERR_FORMAT);
    DRR_CONSTANT(ERR_MISMATCH);
    DRR_CONSTANT(ERR_UNSUPPORTED);
    DRR_CONSTANT(ERR_NOT_FINITE);
    DRR_CONSTANT(ERR_GEOMETRY);
    DRR_CONSTANT(ERR_CAPACITY);
    DRR_CONSTANT(ERR_INTERNAL);
    DRR_CONSTANT(ERR_VERSION);
    DRR_CONSTANT(ERR_CHECKSUM);
    DRR_CONSTANT(ERR_TRUNCATED);
    DRR_CONSTANT(ERR_THREAD);
    DRR_CONSTANT(FEATURE_SIDDON);
    DRR_CONSTANT(FEATURE_TRILINEAR);
    DRR_CONSTANT(FEATURE_LIGHTFIELD);
    DRR_CONSTANT(FEATURE_REGISTRATION);
    DRR_CONSTANT(METHOD_SIDDON);
    DRR_CONSTANT(METHOD_TRILINEAR);
    DRR_CONSTANT(METHOD_LIGHTFIELD);
    DRR_CONSTANT(MAPPING_NONE);
    DRR_CONSTANT(MAPPING_POLYNOMIAL);
    DRR_CONSTANT(MAPPING_TABLE);
    DRR_CONSTANT(SLAB_FORMAT_VERSION);
    DRR_CONSTANT(SLAB_HEADER_BYTES);
    DRR_CONSTANT(SLAB_ALIGNMENT);
    DRR_CONSTANT(SLAB_F32);
    DRR_CONSTANT(SLAB_F16);
    DRR_CONSTANT(SLAB_U16);
    DRR_CONSTANT(FIRMNESS_EVALUATIONS);
    DRR_CONSTANT(MAX_REGISTER_LEVELS);
    DRR_CONSTANT(OPTIMIZER_BEST_NEIGHBOUR);
    DRR_CONSTANT(OPTIMIZER_NELDER_MEAD);
    DRR_CONSTANT(MEASURE_NCC);
    DRR_CONSTANT(MEASURE_GRADIENT_CORRELATION);
    DRR_CONSTANT(MEASURE_MUTUAL_INFORMATION);
    DRR_CONSTANT(REGISTER_CONVERGED);
    DRR_CONSTANT(REGISTER_EVALUATION_BUDGET);
    DRR_CONSTANT(REGISTER_TIME_BUDGET);
    DRR_CONSTANT(REGISTER_AT_BOUND);
    DRR_CONSTANT(REGISTER_DEGENERATE);
    DRR_CONSTANT(DOUBT_OUTCOME);
    DRR_CONSTANT(DOUBT_LOW_SIMILARITY);
    DRR_CONSTANT(DOUBT_BEYOND_SEARCH);
#undef DRR_CONSTANT
}

}  // namespace
}  // namespace drr::python

PYBIND11_MODULE(_drr, m) {
    using namespace drr::python;
    m.doc() = "The drr C API (drr.h) for Python; use the package drr, which wraps it.";
    // The host tools' Session (which the contexts are) and check() raise drr::tools::DrrError.
    py::register_exception_translator([](std::exception_ptr raised) {
        try {
            if (raised) std::rethrow_exception(raised);
        } catch (const drr::tools::DrrError &e) {
            raise_drr_error(e.status(), e.call());
        } catch (const py::cast_error &e) {
            // An argument of the wrong type that no check named first: TypeError, not pybind11's RuntimeError.
            PyErr_SetString(PyExc_TypeError, e.what());
        }
    });
    bind_constants(m);
    m.def("version", &drr_version_number, "drr_version_number() of the linked library: MAJOR * 10000 + MINOR * 100 + PATCH");
    m.def("compiled_features", &drr_compiled_features, "the FEATURE_* bits this build of the library holds");
    m.def("status_string", &drr_status_string, py::arg("status"), "drr_status_string(): \"DRR_ERR_RANGE: ...\"");
    m.def(
        "release_thread",
        [] {
            drr_status status = DRR_OK;
            {
                py::gil_scoped_release unlocked;
                status = drr_release_thread();
            }
            check(status, "drr_release_thread");
        },
        "drr_release_thread(): unbinds every context bound to the calling thread and tears its OpenMP team down. "
        "A Python thread that rendered calls it last, before it ends.");
    bind_views(m);
    py::class_<Context> context = bind_context(m);
    bind_slabs(m, context);
    bind_register(context);
    bind_readers(m, context);
    bind_couch(m);
}
