// SPDX-License-Identifier: Apache-2.0
#pragma once
// The one exception the file-format code throws: a std::runtime_error whose message names the file
// and the problem, e.g. "ct.mha: DimSize has 2 values, expected 3".
#include <stdexcept>
#include <string>

namespace drr::io {

class FileError : public std::runtime_error {
public:
    // path: the file as the caller named it; problem: what is wrong with it, in words.
    FileError(const std::string &path, const std::string &problem)
        : std::runtime_error(path + ": " + problem), path_(path) {}

    // The file the error is about (what() also holds it, followed by the problem).
    const std::string &path() const noexcept { return path_; }

private:
    std::string path_;
};

}  // namespace drr::io
