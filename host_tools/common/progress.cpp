// SPDX-License-Identifier: Apache-2.0
#include "common/progress.hpp"

#include <cstdio>

#include <unistd.h>

namespace drr::tools {
namespace {

std::string clock_text(double seconds) {
    const long s = long(seconds + 0.5);
    char text[32];
    std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
    return text;
}

}  // namespace

Progress::Progress(std::string label, std::uint64_t total, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      terminal_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

void Progress::advance(std::uint64_t done_now) {
    done_ += done_now;
    const auto now = std::chrono::steady_clock::now();
    const int decile = total_ == 0 ? 10 : int(10 * done_ / total_);
    // The last item is left to finish(), which draws the final line.
    if (done_ < total_ && (terminal_ ? now - last_draw_ >= std::chrono::milliseconds(200) : decile > last_decile_)) {
        last_decile_ = decile;
        last_draw_ = now;
        draw(false);
    }
}

void Progress::finish() { draw(true); }

void Progress::draw(bool final_line) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double fraction = total_ == 0 ? 1.0 : double(done_) / double(total_);
    const double rate = elapsed > 0.0 ? double(done_) / elapsed : 0.0;
    const double left = rate > 0.0 ? double(total_ - done_) / rate : 0.0;
    constexpr int width = 30;
    std::string bar(std::size_t(fraction * width + 0.5), '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "%s%s [%s] %5.1f%% %llu/%llu %s, %.1f %s/s, %s %s%s", terminal_ ? "\r" : "", label_.c_str(),
                 bar.c_str(), 100.0 * fraction, static_cast<unsigned long long>(done_),
                 static_cast<unsigned long long>(total_), unit_.c_str(), rate, unit_.c_str(),
                 final_line ? clock_text(elapsed).c_str() : clock_text(left).c_str(), final_line ? "taken" : "left",
                 terminal_ && !final_line ? "" : "\n");
    std::fflush(stderr);
}

}  // namespace drr::tools
