// SPDX-License-Identifier: Apache-2.0
#pragma once
// A fresh folder per test case (and process: ctest runs test cases in parallel), removed at the end.
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace drr::test {

struct TempDir {
    std::filesystem::path dir;
    explicit TempDir(const std::string &name) {
        dir = std::filesystem::temp_directory_path() / ("drr_test_io_" + name + "_" + std::to_string(::getpid()));
        std::filesystem::remove_all(dir);
        std::filesystem::create_directories(dir);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
    }
    TempDir(const TempDir &) = delete;
    TempDir &operator=(const TempDir &) = delete;
    std::string file(const std::string &name) const { return (dir / name).string(); }
};

}  // namespace drr::test
