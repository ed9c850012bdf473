// SPDX-License-Identifier: Apache-2.0
#pragma once
// A progress bar on stderr for long builds: done / total, rate and time left. On a terminal it
// redraws one line (at most 5 times a second); otherwise it prints a line every 10%.
#include <chrono>
#include <cstdint>
#include <string>

namespace drr::tools {

class Progress {
public:
    Progress(std::string label, std::uint64_t total, std::string unit);
    void advance(std::uint64_t done_now);  // done_now more items are done
    void finish();                         // the final line, with the total time

private:
    void draw(bool final_line);

    std::string label_, unit_;
    std::uint64_t total_, done_ = 0;
    bool terminal_;
    int last_decile_ = -1;
    std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace drr::tools
