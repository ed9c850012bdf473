// SPDX-License-Identifier: Apache-2.0
#pragma once
// drr-timing's command line, parsed by hand (no CLI library on the target): small and strict.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "drr/drr.h"

namespace drr::timing {

// The default detector: the default scene's 512^2 pixels binned 2 x 2 over the same 400 mm field.
inline constexpr int default_pixels = 256;

struct TimingOptions {
    int32_t method = DRR_METHOD_SIDDON;  // parse_options(): the first method the library holds
    int views = 1;                       // 1: the default scene's AP view; 2: and a lateral one
    bool views_given = false;            // else, with --slab, one view per slab
    int cols = default_pixels, rows = default_pixels;
    bool size_given = false;
    int threads = 0;  // 0: the CPUs this process may run on
    int renders = 200;
    int registrations = 5;  // parse_options(): 0 when the library has no registration
    bool pin = false;
    std::vector<std::string> slabs;  // --slab, once per view: attach these instead of building slabs
    std::string csv;                 // per-call latencies, if given
};

enum class ParseOutcome { run, help, usage_error };

// A whole decimal number in lo..hi, nothing before or after it, into `out`; false (out untouched)
// for anything else.
bool parse_int(const char *text, long lo, long hi, int &out);

// Parses argv into `out`; on a usage error `error` says why.
ParseOutcome parse_options(int argc, const char *const *argv, TimingOptions &out, std::string &error);

void print_usage(std::FILE *to);

const char *method_name(int32_t method);

// The DRR_FEATURE_* bit a DRR_METHOD_* renders with.
uint32_t feature_of(int32_t method);

}  // namespace drr::timing
