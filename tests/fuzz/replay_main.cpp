// SPDX-License-Identifier: Apache-2.0
// Replays fuzz inputs without libFuzzer: every file named on the command line, or found in a
// folder named there, is passed to LLVMFuzzerTestOneInput once. A crash or abort fails the run;
// ctest runs this on every seed corpus and every kept crash (tests/fuzz/corpus/<target>/).
// Prints how many calls of each kind the target accepted (drr::fuzz::count_accepted).
// --expect-accepted=KIND (repeatable) fails the run when no call of KIND was accepted;
// --expect-accepted alone, when none of any kind was.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size);

int main(int argc, char **argv) {
    std::vector<std::filesystem::path> files;
    std::vector<std::string> expected;  // kinds that must have been accepted
    bool expect_any = false;
    const std::string option = "--expect-accepted";
    for (int i = 1; i < argc; ++i) {
        const std::string text(argv[i]);
        if (text == option) {
            expect_any = true;
            continue;
        }
        if (text.rfind(option + "=", 0) == 0) {
            expected.push_back(text.substr(option.size() + 1));
            continue;
        }
        if (text.rfind("--", 0) == 0) {
            std::fprintf(stderr, "replay: unknown option %s\n", text.c_str());
            return 2;
        }
        const std::filesystem::path arg(text);
        if (std::filesystem::is_directory(arg)) {
            for (const auto &entry : std::filesystem::directory_iterator(arg))
                if (entry.is_regular_file()) files.push_back(entry.path());
        } else {
            files.push_back(arg);
        }
    }
    std::sort(files.begin(), files.end());  // a fixed order: the same run every time
    if (files.empty()) {
        std::fprintf(stderr, "replay: no inputs\n");
        return 1;
    }
    for (const auto &file : files) {
        std::ifstream in(file, std::ios::binary);
        const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        if (!in.eof() && in.fail()) {
            std::fprintf(stderr, "replay: cannot read %s\n", file.string().c_str());
            return 1;
        }
        LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t *>(bytes.data()), bytes.size());
    }
    const auto &counts = drr::fuzz::accepted_counts();
    std::size_t total = 0;
    for (const auto &[kind, n] : counts) total += n;
    std::printf("replayed %zu inputs, %zu accepted calls\n", files.size(), total);
    for (const auto &[kind, n] : counts) std::printf("  %zu accepted: %s\n", n, kind.c_str());
    int status = 0;
    if (expect_any && total == 0) {
        std::fprintf(stderr, "replay: no call was accepted (--expect-accepted)\n");
        status = 1;
    }
    for (const std::string &kind : expected)
        if (counts.count(kind) == 0) {
            std::fprintf(stderr, "replay: no accepted %s (--expect-accepted=%s)\n", kind.c_str(), kind.c_str());
            status = 1;
        }
    return status;
}
