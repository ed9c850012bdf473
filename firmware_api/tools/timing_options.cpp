// SPDX-License-Identifier: Apache-2.0
#include "timing_options.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace drr::timing {

bool parse_int(const char *text, long lo, long hi, int &out) {
    if (text == nullptr || *text == '\0') return false;
    errno = 0;
    char *end = nullptr;
    const long value = std::strtol(text, &end, 10);
    if (errno != 0 || *end != '\0' || value < lo || value > hi) return false;
    out = int(value);
    return true;
}

uint32_t feature_of(int32_t method) {
    return method == DRR_METHOD_SIDDON      ? DRR_FEATURE_SIDDON
           : method == DRR_METHOD_TRILINEAR ? DRR_FEATURE_TRILINEAR
                                            : DRR_FEATURE_LIGHTFIELD;
}

const char *method_name(int32_t method) {
    return method == DRR_METHOD_SIDDON ? "siddon" : method == DRR_METHOD_TRILINEAR ? "trilinear" : "lightfield";
}

void print_usage(std::FILE *to) {
    std::fprintf(to,
                 "usage: drr-timing [options]\n"
                 "Times drr_render() and drr_register() on the default phantom in fixed memory.\n"
                 "  --method M          siddon, trilinear or lightfield (the first the library holds)\n"
                 "  --views N           1 (the default scene's AP view) or 2 (and a lateral view) (1)\n"
                 "  --cols N, --rows N  detector pixels, %d..%d, over the default scene's 400 mm field (%d x %d)\n"
                 "  --threads N         1..%d (the CPUs this process may run on)\n"
                 "  --renders N         timed drr_render() calls, 1..10000000 (200)\n"
                 "  --registrations N   timed drr_register() calls, 0..100000; 0 skips them (5; 0 if the\n"
                 "                      library has no registration)\n"
                 "  --pin               pin OpenMP thread i to CPU i before timing\n"
                 "  --slab PATH         lightfield: attach this slab file (once per view, in view order)\n"
                 "                      instead of building a small slab in memory; views from the slabs\n"
                 "  --csv PATH          write every call's latency to PATH\n"
                 "  --help              this text\n",
                 DRR_MIN_LEVEL_PIXELS, DRR_MAX_DETECTOR_PIXELS, default_pixels, default_pixels, DRR_MAX_THREADS);
}

namespace {

bool compiled(uint32_t feature) { return (drr_compiled_features() & feature) != 0; }

// A feature-trimmed library (drr_compiled_features()): the first method it holds, and registrations
// only when it has them.
void default_to_the_build(TimingOptions &o) {
    for (int32_t method : {DRR_METHOD_SIDDON, DRR_METHOD_TRILINEAR, DRR_METHOD_LIGHTFIELD})
        if (compiled(feature_of(method))) {
            o.method = method;
            break;
        }
    if (!compiled(DRR_FEATURE_REGISTRATION)) o.registrations = 0;
}

// What the options ask of the library that this build left out; empty when it holds it all.
std::string missing_from_the_build(const TimingOptions &o) {
    if (!compiled(feature_of(o.method)))
        return std::string("--method ") + method_name(o.method) + ": not in this build of the library";
    if (o.registrations > 0 && !compiled(DRR_FEATURE_REGISTRATION))
        return "--registrations: this build of the library has no registration (give --registrations 0)";
    if (o.method == DRR_METHOD_LIGHTFIELD && o.slabs.empty() && !compiled(DRR_FEATURE_SIDDON))
        return "--method lightfield: this build has no Siddon to build a slab with; give --slab files";
    return "";
}

}  // namespace

ParseOutcome parse_options(int argc, const char *const *argv, TimingOptions &out, std::string &error) {
    TimingOptions o;
    default_to_the_build(o);
    bool cols_given = false, rows_given = false;
    for (int i = 1; i < argc; ++i) {
        const std::string name = argv[i];
        if (name == "--help" || name == "-h") return ParseOutcome::help;
        if (name == "--pin") {
            o.pin = true;
            continue;
        }
        const bool takes_value = name == "--method" || name == "--views" || name == "--cols" || name == "--rows" ||
                                 name == "--threads" || name == "--renders" || name == "--registrations" ||
                                 name == "--slab" || name == "--csv";
        if (!takes_value) {
            error = "unknown option '" + name + "'";
            return ParseOutcome::usage_error;
        }
        if (i + 1 >= argc) {
            error = name + " needs a value";
            return ParseOutcome::usage_error;
        }
        const char *value = argv[++i];
        bool ok = true;
        if (name == "--method") {
            const std::string m = value;
            o.method = m == "siddon"       ? DRR_METHOD_SIDDON
                       : m == "trilinear"  ? DRR_METHOD_TRILINEAR
                       : m == "lightfield" ? DRR_METHOD_LIGHTFIELD
                                           : 0;
            ok = o.method != 0;
        } else if (name == "--views") {
            ok = parse_int(value, 1, 2, o.views);
            o.views_given = true;
        } else if (name == "--cols") {
            ok = parse_int(value, DRR_MIN_LEVEL_PIXELS, DRR_MAX_DETECTOR_PIXELS, o.cols);
            cols_given = true;
        } else if (name == "--rows") {
            ok = parse_int(value, DRR_MIN_LEVEL_PIXELS, DRR_MAX_DETECTOR_PIXELS, o.rows);
            rows_given = true;
        } else if (name == "--threads") {
            ok = parse_int(value, 1, DRR_MAX_THREADS, o.threads);
        } else if (name == "--renders") {
            ok = parse_int(value, 1, 10000000, o.renders);
        } else if (name == "--registrations") {
            ok = parse_int(value, 0, 100000, o.registrations);
        } else if (name == "--slab") {
            o.slabs.push_back(value);
            ok = *value != '\0';
        } else {
            o.csv = value;
            ok = *value != '\0';
        }
        if (!ok) {
            error = "bad value '" + std::string(value) + "' for " + name;
            return ParseOutcome::usage_error;
        }
    }
    o.size_given = cols_given || rows_given;
    if (!o.slabs.empty()) {
        if (o.method != DRR_METHOD_LIGHTFIELD) {
            error = "--slab goes with --method lightfield";
            return ParseOutcome::usage_error;
        }
        if (o.size_given) {
            error = "--slab takes the detector from the slab: no --cols or --rows with it";
            return ParseOutcome::usage_error;
        }
        if (o.views_given && std::size_t(o.views) != o.slabs.size()) {
            error = "--views " + std::to_string(o.views) + " needs as many --slab files";
            return ParseOutcome::usage_error;
        }
        if (o.slabs.size() > 2) {
            error = "at most 2 --slab files (one per view)";
            return ParseOutcome::usage_error;
        }
        o.views = int(o.slabs.size());
    }
    error = missing_from_the_build(o);
    if (!error.empty()) return ParseOutcome::usage_error;
    out = o;
    return ParseOutcome::run;
}

}  // namespace drr::timing
