// SPDX-License-Identifier: Apache-2.0
#pragma once
// Parsing of the small value lists the command lines take ("x,y,z", "512x384", a pose).
// Each function throws std::invalid_argument with a message that quotes the text.
#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include "drr/drr.h"

namespace drr::tools {

// "a,b,c,..." with exactly `count` finite numbers.
std::vector<double> parse_numbers(const std::string &text, std::size_t count, const std::string &what);

// "x,y,z": three finite numbers.
std::array<double, 3> parse_triple(const std::string &text, const std::string &what);

// "COLSxROWS" (or a single number N for N x N), each 1..DRR_MAX_DETECTOR_PIXELS.
std::array<int, 2> parse_size(const std::string &text);

// "rx,ry,rz,tx,ty,tz": degrees and mm.
drr_pose parse_pose(const std::string &text);

// "0,30,45.5": one or more finite numbers.
std::vector<double> parse_number_list(const std::string &text, const std::string &what);

// "a,b,c": the non-empty items of a comma-separated list, as they are.
std::vector<std::string> split_list(const std::string &text);

// printf into a std::string, for the short cells of the tools' tables (at most 255 characters).
template <typename... Args>
std::string format(const char *pattern, Args... args) {
    char text[256];
    std::snprintf(text, sizeof text, pattern, args...);
    return text;
}

// "1,2,4": positive integers.
std::vector<int> parse_int_list(const std::string &text, const std::string &what);

}  // namespace drr::tools
