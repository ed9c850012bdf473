// SPDX-License-Identifier: Apache-2.0
#pragma once
// A calibration curve as a clinic keeps it: a small text table of HU and linear attenuation per mm,
// one point per line, measured with a phantom of known materials for its beam.
#include <array>
#include <string>
#include <vector>

namespace drr::io {

// One point: {HU, mu per mm}.
using CurvePoint = std::array<double, 2>;

// Reads `path`: per line two numbers, HU then mu per mm, separated by a comma, a semicolon, a tab
// or blanks; blank lines and text after '#' are ignored; the first line may name the columns.
// Only the text is read here: whether the points make a curve (order, range) is checked where the
// curve is used (common/ct_input.cpp). Throws FileError naming the file and the line for a line
// that is not two numbers, and for a file that cannot be read or holds no point.
std::vector<CurvePoint> read_calibration_csv(const std::string &path);

}  // namespace drr::io
