// SPDX-License-Identifier: Apache-2.0
#pragma once
// A small, dependency-free SVG scatter/line plot writer for the "error against run time" report:
// several series of (x, y) points on log or linear axes, optional dashed reference lines (e.g. a
// 3 ms target), a legend and per-point labels. The output is deterministic: the same PlotSpec
// gives the same bytes whatever the process locale, so reports can be diffed and checked in.
#include <string>
#include <utility>
#include <vector>

namespace drr::report {

struct PlotPoint {
    double x;
    double y;
    std::string label;  // drawn in small text next to the marker (e.g. "253 MB"); may be empty
};

struct PlotSeries {
    std::string name;  // shown in the legend
    std::vector<PlotPoint> points;
    bool connect = true;  // true: polyline through the points sorted by x; false: markers only
    bool sort_by_x = true;  // with connect: false joins the points in the caller's order instead
};

struct PlotSpec {
    std::string title;
    std::string x_label;  // e.g. "ms per DRR (log)"
    std::string y_label;  // e.g. "RMSE against Siddon (log)"
    std::vector<PlotSeries> series;
    bool log_x = true, log_y = true;
    // Dashed reference lines with a caption: vertical at an x value, horizontal at a y value.
    // They widen the axis range so they are always visible; on a log axis non-positive ones are skipped.
    std::vector<std::pair<double, std::string>> x_marks;
    std::vector<std::pair<double, std::string>> y_marks;
    int width = 900, height = 600;  // pixels; values below 320 x 240 are raised to that
};

// The whole SVG document. Points that are not finite, beyond 1e+-300 in magnitude, or not
// positive on a log axis are skipped and do not count for the axis range (marks likewise). With
// nothing left to plot the document still holds the title and a "no data" note.
std::string svg_plot(const PlotSpec &spec);

// svg_plot() written to `path` (overwritten). Throws std::runtime_error "<path>: <problem>" if the
// file cannot be opened or written.
void write_svg_plot(const std::string &path, const PlotSpec &spec);

}  // namespace drr::report
