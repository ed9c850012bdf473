// SPDX-License-Identifier: Apache-2.0
#include "io/calibration_csv.hpp"

#include <cctype>
#include <cstdlib>
#include <fstream>

#include "io/file_error.hpp"

namespace drr::io {
namespace {

// The fields of a line, split at commas, semicolons, tabs and blanks.
std::vector<std::string> fields_of(const std::string &line) {
    std::vector<std::string> fields;
    std::string field;
    for (char c : line) {
        if (c == ',' || c == ';' || std::isspace(static_cast<unsigned char>(c))) {
            if (!field.empty()) fields.push_back(field);
            field.clear();
        } else {
            field += c;
        }
    }
    if (!field.empty()) fields.push_back(field);
    return fields;
}

// The whole field as a finite number.
bool number_of(const std::string &field, double *out) {
    char *end = nullptr;
    const double value = std::strtod(field.c_str(), &end);
    if (end != field.c_str() + field.size()) return false;
    *out = value;
    return true;
}

}  // namespace

std::vector<CurvePoint> read_calibration_csv(const std::string &path) {
    std::ifstream in(path);
    if (!in) throw FileError(path, "cannot open the calibration curve");
    std::vector<CurvePoint> points;
    std::string line;
    bool first_content = true;
    for (int number = 1; std::getline(in, line); ++number) {
        const std::size_t hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        const std::vector<std::string> fields = fields_of(line);
        if (fields.empty()) continue;
        CurvePoint p{};
        const bool numbers = fields.size() == 2 && number_of(fields[0], &p[0]) && number_of(fields[1], &p[1]);
        const bool header = first_content && !numbers && !number_of(fields[0], &p[0]);
        first_content = false;
        if (header) continue;
        if (!numbers)
            throw FileError(path,
                            "line " + std::to_string(number) + " is not two numbers (HU, mu per mm): '" + line + "'");
        points.push_back(p);
    }
    if (in.bad()) throw FileError(path, "cannot read the calibration curve");
    if (points.empty()) throw FileError(path, "holds no point of a calibration curve");
    return points;
}

}  // namespace drr::io
