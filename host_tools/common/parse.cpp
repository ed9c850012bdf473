// SPDX-License-Identifier: Apache-2.0
#include "common/parse.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace drr::tools {
namespace {

std::vector<std::string> split(const std::string &text, char separator) {
    std::vector<std::string> parts;
    std::string part;
    std::istringstream in(text);
    while (std::getline(in, part, separator)) parts.push_back(part);
    if (!text.empty() && text.back() == separator) parts.emplace_back();
    return parts;
}

double to_number(const std::string &part, const std::string &text, const std::string &what) {
    std::size_t used = 0;
    double value = 0.0;
    try {
        value = std::stod(part, &used);
    } catch (const std::exception &) {
        used = 0;
    }
    if (used == 0 || part.find_first_not_of(" \t", used) != std::string::npos || !std::isfinite(value))
        throw std::invalid_argument(what + ": '" + text + "' is not a list of finite numbers");
    return value;
}

}  // namespace

std::vector<double> parse_numbers(const std::string &text, std::size_t count, const std::string &what) {
    const std::vector<std::string> parts = split(text, ',');
    if (parts.size() != count)
        throw std::invalid_argument(what + ": '" + text + "' has " + std::to_string(parts.size()) +
                                    " values, expected " + std::to_string(count));
    std::vector<double> values;
    for (const std::string &part : parts) values.push_back(to_number(part, text, what));
    return values;
}

std::array<double, 3> parse_triple(const std::string &text, const std::string &what) {
    const std::vector<double> v = parse_numbers(text, 3, what);
    return {v[0], v[1], v[2]};
}

std::array<int, 2> parse_size(const std::string &text) {
    std::vector<std::string> parts = split(text, 'x');
    if (parts.size() == 1) parts.push_back(parts[0]);
    if (parts.size() != 2) throw std::invalid_argument("--size: '" + text + "' is not COLSxROWS");
    std::array<int, 2> size{};
    for (int i = 0; i < 2; ++i) {
        const double value = to_number(parts[i], text, "--size");
        if (value != std::floor(value) || value < 1 || value > DRR_MAX_DETECTOR_PIXELS)
            throw std::invalid_argument("--size: '" + text + "' needs whole numbers from 1 to " +
                                        std::to_string(DRR_MAX_DETECTOR_PIXELS));
        size[i] = int(value);
    }
    return size;
}

drr_pose parse_pose(const std::string &text) {
    const std::vector<double> v = parse_numbers(text, 6, "--pose");
    return drr_pose{v[0], v[1], v[2], v[3], v[4], v[5]};
}

std::vector<double> parse_number_list(const std::string &text, const std::string &what) {
    std::vector<double> values;
    for (const std::string &part : split(text, ',')) values.push_back(to_number(part, text, what));
    if (values.empty()) throw std::invalid_argument(what + ": empty list");
    return values;
}

std::vector<int> parse_int_list(const std::string &text, const std::string &what) {
    std::vector<int> values;
    for (const std::string &part : split(text, ',')) {
        const double value = to_number(part, text, what);
        if (value != std::floor(value) || value < 1 || value > 1e6)
            throw std::invalid_argument(what + ": '" + text + "' needs positive whole numbers");
        values.push_back(int(value));
    }
    if (values.empty()) throw std::invalid_argument(what + ": empty list");
    return values;
}

std::vector<std::string> split_list(const std::string &text) {
    std::vector<std::string> items;
    for (std::string &part : split(text, ','))
        if (!part.empty()) items.push_back(std::move(part));
    return items;
}

}  // namespace drr::tools
