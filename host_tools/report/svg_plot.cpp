// SPDX-License-Identifier: Apache-2.0
// svg_plot / write_svg_plot (see svg_plot.hpp).
//
// The document is built as one string by small append_* functions, one per kind of element. All
// numbers go through std::to_chars or integer formatting, never printf/iostream number output,
// because those follow the process locale and would make the bytes depend on it.
#include "svg_plot.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace drr::report {
namespace {

// ---------------------------------------------------------------------------------------------
// Look: fixed constants, so a plot looks the same in every report.

// Okabe & Ito's colour-blind-safe palette, minus its yellow, which is unreadable on white.
constexpr std::array<const char *, 7> kPalette = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                   "#E69F00", "#56B4E9", "#000000"};

// Shapes cycle with a period (6) prime to the palette's (7), so the first 42 series all differ
// in colour-and-shape, and any two neighbours differ in both.
enum class Shape { circle, square, triangle, diamond, triangle_down, plus };
constexpr std::array<Shape, 6> kShapes = {Shape::circle,  Shape::square,        Shape::triangle,
                                          Shape::diamond, Shape::triangle_down, Shape::plus};

constexpr int kMinWidth = 320;
constexpr int kMinHeight = 240;
constexpr double kTitleFont = 16;
constexpr double kAxisLabelFont = 13;
constexpr double kTickFont = 11;
constexpr double kLegendFont = 12;
constexpr double kPointLabelFont = 10;
constexpr double kMarkFont = 11;
constexpr double kMarkerRadius = 4.5;
constexpr double kLegendRow = 20;

// ---------------------------------------------------------------------------------------------
// Text and numbers.

// `value` with `decimals` fractional digits, locale-independent.
std::string fixed(double value, int decimals) {
    // 512 covers the longest finite double in fixed notation (309 integer digits) plus decimals.
    std::array<char, 512> buffer{};
    const auto result =
        std::to_chars(buffer.data(), buffer.data() + buffer.size(), value, std::chars_format::fixed, decimals);
    if (result.ec != std::errc()) return "0";
    std::string text(buffer.data(), result.ptr);
    // Rounding noise can give "-0.00"; spell zero one way so equal plots give equal bytes.
    if (text.front() == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
    return text;
}

// An SVG coordinate: a hundredth of a pixel is finer than any renderer resolves.
std::string px(double value) { return fixed(value, 2); }

// Text safe inside an element or a double-quoted attribute. Control characters other than tab,
// newline and carriage return are not allowed anywhere in XML 1.0, so they become '?'.
std::string xml_escape(const std::string &text) {
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
        switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        case '\'': out += "&apos;"; break;
        default:
            const auto byte = static_cast<unsigned char>(c);
            out += (byte < 0x20 && c != '\t' && c != '\n' && c != '\r') ? '?' : c;
        }
    }
    return out;
}

// Rough rendered width of `text`: sans-serif glyphs average about 0.6 em. UTF-8 continuation
// bytes are not counted so "µs" is two characters, not three.
double text_width(const std::string &text, double font_size) {
    const auto characters = std::count_if(text.begin(), text.end(), [](char c) {
        return (static_cast<unsigned char>(c) & 0xC0) != 0x80;
    });
    return 0.6 * font_size * static_cast<double>(characters);
}

// The tick value n * 10^exponent written exactly from its integer parts, so labels never show
// binary rounding such as 0.30000000000000004. Plain notation keeps max(0, -exponent) decimals so
// the labels of one linear axis line up ("1.20", "1.25"); scientific drops trailing zeros ("2.5e-5").
std::string scaled_integer_label(long long n, int exponent, bool scientific) {
    if (n == 0 && (scientific || exponent >= 0)) return "0";
    const std::string sign = n < 0 ? "-" : "";
    std::string digits = std::to_string(n < 0 ? -n : n);
    if (scientific) {
        const int leading = exponent + static_cast<int>(digits.size()) - 1;
        digits.erase(digits.find_last_not_of('0') + 1);
        const std::string mantissa = digits.size() > 1 ? digits.substr(0, 1) + "." + digits.substr(1) : digits;
        return sign + mantissa + "e" + std::to_string(leading);
    }
    if (exponent >= 0) return sign + digits + std::string(static_cast<std::size_t>(exponent), '0');
    const auto fraction = static_cast<std::size_t>(-exponent);
    if (digits.size() <= fraction) digits.insert(0, fraction - digits.size() + 1, '0');
    const std::size_t split = digits.size() - fraction;
    return sign + digits.substr(0, split) + "." + digits.substr(split);
}

// ---------------------------------------------------------------------------------------------
// Data and ranges.

// A closed interval in axis units: the value on a linear axis, log10(value) on a log axis.
struct Span {
    double lo, hi;
};

// Beyond 1e+-300 the range and tick arithmetic (widths, powers of ten) would overflow or
// underflow, and no report needs such values, so they are skipped like non-finite ones.
bool plottable(double value, bool log) {
    constexpr double kLimit = 1e300;
    return std::isfinite(value) && std::abs(value) <= kLimit && (!log || value >= 1 / kLimit);
}

double to_axis_units(double value, bool log) { return log ? std::log10(value) : value; }

// A series reduced to the points that can be drawn, sorted by x for its polyline (unless the
// caller's order is the curve).
struct VisibleSeries {
    const PlotSeries *source;
    std::size_t index;  // position in PlotSpec::series; picks colour and shape
    std::vector<PlotPoint> points;
};

std::vector<VisibleSeries> visible_series(const PlotSpec &spec) {
    std::vector<VisibleSeries> result;
    for (std::size_t i = 0; i < spec.series.size(); ++i) {
        VisibleSeries visible{&spec.series[i], i, {}};
        for (const PlotPoint &point : spec.series[i].points)
            if (plottable(point.x, spec.log_x) && plottable(point.y, spec.log_y)) visible.points.push_back(point);
        // Stable, so points with equal x keep the caller's order and the output stays deterministic.
        if (spec.series[i].sort_by_x)
            std::stable_sort(visible.points.begin(), visible.points.end(),
                             [](const PlotPoint &a, const PlotPoint &b) { return a.x < b.x; });
        result.push_back(std::move(visible));
    }
    return result;
}

bool has_points(const std::vector<VisibleSeries> &visible) {
    return std::any_of(visible.begin(), visible.end(), [](const VisibleSeries &s) { return !s.points.empty(); });
}

// Extent of one coordinate (`member` is &PlotPoint::x or &PlotPoint::y) over the visible points
// and the plottable reference marks. Requires has_points(visible).
Span data_span(const std::vector<VisibleSeries> &visible, double PlotPoint::*member,
               const std::vector<std::pair<double, std::string>> &marks, bool log) {
    Span span{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    const auto include = [&](double value) {
        const double units = to_axis_units(value, log);
        span.lo = std::min(span.lo, units);
        span.hi = std::max(span.hi, units);
    };
    for (const VisibleSeries &series : visible)
        for (const PlotPoint &point : series.points) include(point.*member);
    for (const auto &mark : marks)
        if (plottable(mark.first, log)) include(mark.first);
    return span;
}

// The span widened so no marker sits on the frame.
Span padded(Span span, bool log) {
    const double width = span.hi - span.lo;
    const double magnitude = std::max(std::abs(span.lo), std::abs(span.hi));
    if (width > 1e-9 * magnitude && width > 0) {
        const double pad = 0.06 * width;
        return {span.lo - pad, span.hi + pad};
    }
    // One distinct value has no width to take a fraction of: open a window around it instead,
    // half a decade on a log axis, 10 % of the value (or +-1 around zero) on a linear one.
    const double middle = 0.5 * (span.lo + span.hi);
    const double half = log ? 0.5 : (std::abs(middle) > 1e-200 ? 0.1 * std::abs(middle) : 1.0);
    return {middle - half, middle + half};
}

// ---------------------------------------------------------------------------------------------
// Geometry.

struct Box {
    double left, top, right, bottom;
};

// Maps data values to pixels along one direction.
struct Axis {
    Span span;  // axis units
    bool log;
    double from_px;  // pixel of span.lo
    double to_px;    // pixel of span.hi

    double pixel(double value) const {
        const double fraction = (to_axis_units(value, log) - span.lo) / (span.hi - span.lo);
        return from_px + fraction * (to_px - from_px);
    }
};

// ---------------------------------------------------------------------------------------------
// Ticks. Each kind of axis offers labellings from rich to sparse and takes the richest whose
// labels do not collide at the axis' pixel length.

struct Tick {
    double value;       // in data units (not log10)
    bool major;         // majors get a darker gridline and a longer tick
    std::string label;  // empty: an unlabelled minor tick
};

std::size_t labelled_count(const std::vector<Tick> &ticks) {
    return static_cast<std::size_t>(
        std::count_if(ticks.begin(), ticks.end(), [](const Tick &t) { return !t.label.empty(); }));
}

// Whether neighbouring labels keep a gap: x labels sit side by side (their width counts), y
// labels are stacked (their height counts).
bool labels_fit(const std::vector<Tick> &ticks, const Axis &axis, bool horizontal) {
    std::vector<std::pair<double, double>> extents;  // centre and half-size, in pixels
    for (const Tick &tick : ticks)
        if (!tick.label.empty())
            extents.emplace_back(axis.pixel(tick.value),
                                 0.5 * (horizontal ? text_width(tick.label, kTickFont) : kTickFont));
    std::sort(extents.begin(), extents.end());
    for (std::size_t i = 1; i < extents.size(); ++i)
        if (extents[i].first - extents[i - 1].first < extents[i].second + extents[i - 1].second + 6) return false;
    return true;
}

// A step of 1, 2 or 5 times a power of ten.
struct NiceStep {
    int mantissa;
    int exponent;
    double value() const { return mantissa * std::pow(10.0, exponent); }
};

// The nice step giving about `target` intervals over `width`.
NiceStep nice_step(double width, int target) {
    const double raw = width / target;
    int exponent = static_cast<int>(std::floor(std::log10(raw)));
    const double normalised = raw / std::pow(10.0, exponent);
    int mantissa = normalised < 1.5 ? 1 : normalised < 3.5 ? 2 : normalised < 7.5 ? 5 : 10;
    if (mantissa == 10) {
        mantissa = 1;
        ++exponent;
    }
    return {mantissa, exponent};
}

// Plain decimals read best near 1; beyond 0.001 .. 99999 "1e-4" style is shorter and clearer.
bool wants_scientific(int leading_exponent) { return leading_exponent < -3 || leading_exponent > 4; }

// Every multiple of `step` in [lo, hi] (data units), all labelled in one notation so they line up.
std::vector<Tick> stepped_ticks(double lo, double hi, NiceStep step) {
    const double step_value = step.value();
    // The small slack keeps a tick that lands on an end despite rounding.
    const auto first = static_cast<long long>(std::ceil(lo / step_value - 1e-9));
    const auto last = static_cast<long long>(std::floor(hi / step_value + 1e-9));
    const double magnitude = std::max(std::abs(lo), std::abs(hi));
    const bool scientific = wants_scientific(static_cast<int>(std::floor(std::log10(magnitude)))) ||
                            wants_scientific(step.exponent);
    std::vector<Tick> ticks;
    for (long long i = first; i <= last && ticks.size() < 100; ++i) {
        const long long n = i * step.mantissa;
        ticks.push_back({static_cast<double>(n) * std::pow(10.0, step.exponent), true,
                         scaled_integer_label(n, step.exponent, scientific)});
    }
    return ticks;
}

// Nice ticks over [lo, hi] in data units: the most intervals whose labels fit on `axis`. When
// none fit, the sparsest set that still has two labels: crowded labels beat no scale.
std::vector<Tick> linear_ticks(double lo, double hi, const Axis &axis, bool horizontal) {
    std::vector<Tick> best;
    for (const int target : {8, 6, 4, 3, 2}) {
        std::vector<Tick> ticks = stepped_ticks(lo, hi, nice_step(hi - lo, target));
        if (best.empty() || labelled_count(ticks) >= 2) best = std::move(ticks);
        if (labelled_count(best) >= 2 && labels_fit(best, axis, horizontal)) break;
    }
    return best;
}

// A log tick m * 10^exponent before its label is written: the notation depends on all of them.
struct LogTick {
    int mantissa;  // 1 for a decade, 2..9 between
    int exponent;
    bool major;
    bool labelled;
};

// Decades in the span, labelled on multiples of `stride` (so sparse labels read 1e-6, 1e-3, 1);
// the others stay as minor ticks unless there are so many that their gridlines would be clutter.
void add_decades(std::vector<LogTick> &ticks, Span span, int stride) {
    const int first = static_cast<int>(std::ceil(span.lo - 1e-9));
    const int last = static_cast<int>(std::floor(span.hi + 1e-9));
    for (int e = first; e <= last; ++e) {
        const bool on_stride = ((e % stride) + stride) % stride == 0;
        if (on_stride || last - first < 40) ticks.push_back({1, e, on_stride, on_stride});
    }
}

// The 2..9 ticks of each decade inside the span; `labelled` lists the mantissas that get labels.
void add_minors(std::vector<LogTick> &ticks, Span span, const std::vector<int> &labelled) {
    for (int e = static_cast<int>(std::floor(span.lo)); e <= static_cast<int>(std::floor(span.hi)); ++e) {
        for (int m = 2; m <= 9; ++m) {
            const double units = std::log10(static_cast<double>(m)) + e;
            if (units < span.lo || units > span.hi) continue;
            const bool has_label = std::find(labelled.begin(), labelled.end(), m) != labelled.end();
            ticks.push_back({m, e, false, has_label});
        }
    }
}

// Labels for log ticks, in one notation for the whole axis so plain and "e" labels never mix.
std::vector<Tick> written_log_ticks(const std::vector<LogTick> &log_ticks) {
    const bool scientific = std::any_of(log_ticks.begin(), log_ticks.end(),
                                        [](const LogTick &t) { return t.labelled && wants_scientific(t.exponent); });
    std::vector<Tick> ticks;
    for (const LogTick &t : log_ticks)
        ticks.push_back({t.mantissa * std::pow(10.0, t.exponent), t.major,
                         t.labelled ? scaled_integer_label(t.mantissa, t.exponent, scientific) : std::string()});
    return ticks;
}

std::vector<Tick> log_tick_set(Span span, int stride, bool with_minors, const std::vector<int> &labelled_minors) {
    std::vector<LogTick> ticks;
    add_decades(ticks, span, stride);
    if (with_minors) add_minors(ticks, span, labelled_minors);
    return written_log_ticks(ticks);
}

// Ticks for a log axis. Minor ticks only over a few decades, where they are far enough apart to
// help. Labels: all of 1..9 if they fit, else 1, 2 and 5, else decades only, thinned until they
// fit; a span too narrow for three labelled log ticks gets plain nice values if those give more.
std::vector<Tick> log_ticks(const Axis &axis, bool horizontal) {
    const Span span = axis.span;
    const bool few_decades = span.hi - span.lo <= 4.5;
    if (few_decades) {
        for (const std::vector<int> &labelled : {std::vector<int>{2, 3, 4, 5, 6, 7, 8, 9}, std::vector<int>{2, 5}}) {
            std::vector<Tick> ticks = log_tick_set(span, 1, true, labelled);
            if (labelled_count(ticks) < 2 || !labels_fit(ticks, axis, horizontal)) continue;
            // Two labels say little; under a decade or so plain values may say more.
            if (labelled_count(ticks) >= 3) return ticks;
            std::vector<Tick> plain = linear_ticks(std::pow(10.0, span.lo), std::pow(10.0, span.hi), axis, horizontal);
            return labelled_count(plain) > labelled_count(ticks) ? plain : ticks;
        }
    }
    std::vector<Tick> ticks = log_tick_set(span, 1, few_decades, {});
    if (labelled_count(ticks) < 2)
        return linear_ticks(std::pow(10.0, span.lo), std::pow(10.0, span.hi), axis, horizontal);
    for (const int stride : {2, 3, 5, 10, 20, 50, 100}) {
        if (labels_fit(ticks, axis, horizontal)) break;
        // Crowded labels still beat a single one, which gives no scale at all.
        std::vector<Tick> thinner = log_tick_set(span, stride, few_decades, {});
        if (labelled_count(thinner) < 2) break;
        ticks = std::move(thinner);
    }
    return ticks;
}

std::vector<Tick> axis_ticks(const Axis &axis, bool horizontal) {
    return axis.log ? log_ticks(axis, horizontal) : linear_ticks(axis.span.lo, axis.span.hi, axis, horizontal);
}

// ---------------------------------------------------------------------------------------------
// Layout.

struct Layout {
    double width, height;
    Box plot;
    Box legend;
};

// Top and bottom of the plot area: fixed bands for the title above and the x labels below. They
// do not depend on the ticks, so the y ticks can be chosen before the left margin is known.
std::pair<double, double> plot_rows(double height, const PlotSpec &spec) {
    return {spec.title.empty() ? 20.0 : 48.0, height - 58};
}

double widest_label(const std::vector<Tick> &ticks, double font_size) {
    double widest = 0;
    for (const Tick &tick : ticks) widest = std::max(widest, text_width(tick.label, font_size));
    return widest;
}

std::string legend_name(const VisibleSeries &series) {
    // Say why a named series is missing rather than leave the reader looking for it.
    return series.points.empty() ? series.source->name + " (no data)" : series.source->name;
}

// Left and right margins sized from the text in them: y tick labels on the left, the legend on the right.
Layout make_layout(double width, double height, const PlotSpec &spec, const std::vector<Tick> &y_ticks,
                   const std::vector<VisibleSeries> &visible) {
    double widest_name = 0;
    for (const VisibleSeries &series : visible)
        widest_name = std::max(widest_name, text_width(legend_name(series), kLegendFont));
    const double legend_width = std::clamp(widest_name + 52, 90.0, 0.3 * width);
    const double left = std::min(28 + widest_label(y_ticks, kTickFont) + 12, 0.25 * width);
    const auto [top, bottom] = plot_rows(height, spec);
    const Box plot{left, top, width - legend_width - 24, bottom};
    const double legend_height = 10 + kLegendRow * static_cast<double>(visible.size());
    const Box legend{plot.right + 12, plot.top, plot.right + 12 + legend_width, plot.top + legend_height};
    return {width, height, plot, legend};
}

// ---------------------------------------------------------------------------------------------
// SVG elements.

void append_line(std::string &out, double x1, double y1, double x2, double y2) {
    out += "<line x1=\"" + px(x1) + "\" y1=\"" + px(y1) + "\" x2=\"" + px(x2) + "\" y2=\"" + px(y2) + "\"/>\n";
}

// `attributes` is raw markup (e.g. text-anchor="end"); `text` is escaped here.
void append_text(std::string &out, double x, double y, const std::string &text, const std::string &attributes) {
    out += "<text x=\"" + px(x) + "\" y=\"" + px(y) + "\"";
    if (!attributes.empty()) out += " " + attributes;
    out += ">" + xml_escape(text) + "</text>\n";
}

void append_polygon(std::string &out, double x, double y, const std::vector<std::pair<double, double>> &offsets,
                    const char *colour) {
    out += "<polygon points=\"";
    for (std::size_t i = 0; i < offsets.size(); ++i) {
        if (i > 0) out += " ";
        out += px(x + offsets[i].first) + "," + px(y + offsets[i].second);
    }
    out += "\" fill=\"" + std::string(colour) + "\"/>\n";
}

// Shapes are scaled to look about as heavy as the circle.
void append_marker(std::string &out, Shape shape, double x, double y, const char *colour) {
    const double r = kMarkerRadius;
    switch (shape) {
    case Shape::circle:
        out += "<circle cx=\"" + px(x) + "\" cy=\"" + px(y) + "\" r=\"" + px(r) + "\" fill=\"" + colour + "\"/>\n";
        break;
    case Shape::square: {
        const double h = 0.9 * r;
        out += "<rect x=\"" + px(x - h) + "\" y=\"" + px(y - h) + "\" width=\"" + px(2 * h) + "\" height=\"" +
               px(2 * h) + "\" fill=\"" + colour + "\"/>\n";
        break;
    }
    case Shape::triangle:
        append_polygon(out, x, y, {{0, -1.3 * r}, {1.15 * r, 0.75 * r}, {-1.15 * r, 0.75 * r}}, colour);
        break;
    case Shape::triangle_down:
        append_polygon(out, x, y, {{0, 1.3 * r}, {1.15 * r, -0.75 * r}, {-1.15 * r, -0.75 * r}}, colour);
        break;
    case Shape::diamond:
        append_polygon(out, x, y, {{0, -1.25 * r}, {1.25 * r, 0}, {0, 1.25 * r}, {-1.25 * r, 0}}, colour);
        break;
    case Shape::plus: {
        const double a = 1.2 * r, b = 0.4 * r;
        append_polygon(out, x, y,
                       {{-b, -a}, {b, -a}, {b, -b}, {a, -b}, {a, b}, {b, b},
                        {b, a}, {-b, a}, {-b, b}, {-a, b}, {-a, -b}, {-b, -b}},
                       colour);
        break;
    }
    }
}

const char *series_colour(std::size_t index) { return kPalette[index % kPalette.size()]; }
Shape series_shape(std::size_t index) { return kShapes[index % kShapes.size()]; }

// ---------------------------------------------------------------------------------------------
// Plot parts.

void append_document_start(std::string &out, const Layout &layout, const std::string &title) {
    const std::string w = fixed(layout.width, 0), h = fixed(layout.height, 0);
    out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    out += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + w + "\" height=\"" + h + "\" viewBox=\"0 0 " + w +
           " " + h + "\" font-family=\"sans-serif\">\n";
    if (!title.empty()) out += "<title>" + xml_escape(title) + "</title>\n";
    // An explicit background: PNG renderings would otherwise be transparent.
    out += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
}

void append_document_end(std::string &out) { out += "</svg>\n"; }

void append_title(std::string &out, const Layout &layout, const std::string &title) {
    if (title.empty()) return;
    append_text(out, layout.width / 2, 30, title,
                "text-anchor=\"middle\" font-size=\"" + fixed(kTitleFont, 0) + "\" font-weight=\"bold\"");
}

void append_no_data(std::string &out, const Layout &layout) {
    append_text(out, layout.width / 2, layout.height / 2, "no data",
                "text-anchor=\"middle\" font-size=\"" + fixed(kAxisLabelFont, 0) + "\" fill=\"#666666\"");
}

// Gridlines first so everything else is drawn over them; minors lighter than majors.
void append_grid(std::string &out, const Box &plot, const Axis &x, const std::vector<Tick> &x_ticks, const Axis &y,
                 const std::vector<Tick> &y_ticks) {
    for (const bool major : {false, true}) {
        out += major ? "<g stroke=\"#cccccc\" stroke-width=\"1\">\n" : "<g stroke=\"#eeeeee\" stroke-width=\"1\">\n";
        for (const Tick &tick : x_ticks)
            if (tick.major == major) append_line(out, x.pixel(tick.value), plot.top, x.pixel(tick.value), plot.bottom);
        for (const Tick &tick : y_ticks)
            if (tick.major == major) append_line(out, plot.left, y.pixel(tick.value), plot.right, y.pixel(tick.value));
        out += "</g>\n";
    }
}

void append_frame(std::string &out, const Box &plot) {
    out += "<rect x=\"" + px(plot.left) + "\" y=\"" + px(plot.top) + "\" width=\"" + px(plot.right - plot.left) +
           "\" height=\"" + px(plot.bottom - plot.top) + "\" fill=\"none\" stroke=\"#333333\" stroke-width=\"1\"/>\n";
}

// Outward ticks below the frame, labels centred under them.
void append_x_ticks(std::string &out, const Box &plot, const Axis &x, const std::vector<Tick> &ticks) {
    out += "<g stroke=\"#333333\" stroke-width=\"1\">\n";
    for (const Tick &tick : ticks) {
        const double at = x.pixel(tick.value);
        append_line(out, at, plot.bottom, at, plot.bottom + (tick.major ? 5 : 3));
    }
    out += "</g>\n<g font-size=\"" + fixed(kTickFont, 0) + "\" fill=\"#333333\" text-anchor=\"middle\">\n";
    for (const Tick &tick : ticks)
        if (!tick.label.empty()) append_text(out, x.pixel(tick.value), plot.bottom + 18, tick.label, "");
    out += "</g>\n";
}

// Outward ticks left of the frame, labels right-aligned; +4 px centres an 11 px digit on its tick
// without relying on dominant-baseline, which some renderers ignore.
void append_y_ticks(std::string &out, const Box &plot, const Axis &y, const std::vector<Tick> &ticks) {
    out += "<g stroke=\"#333333\" stroke-width=\"1\">\n";
    for (const Tick &tick : ticks) {
        const double at = y.pixel(tick.value);
        append_line(out, plot.left - (tick.major ? 5 : 3), at, plot.left, at);
    }
    out += "</g>\n<g font-size=\"" + fixed(kTickFont, 0) + "\" fill=\"#333333\" text-anchor=\"end\">\n";
    for (const Tick &tick : ticks)
        if (!tick.label.empty()) append_text(out, plot.left - 8, y.pixel(tick.value) + 4, tick.label, "");
    out += "</g>\n";
}

void append_axis_labels(std::string &out, const Layout &layout, const PlotSpec &spec) {
    const Box &plot = layout.plot;
    const std::string font = "font-size=\"" + fixed(kAxisLabelFont, 0) + "\" text-anchor=\"middle\"";
    if (!spec.x_label.empty()) append_text(out, (plot.left + plot.right) / 2, plot.bottom + 44, spec.x_label, font);
    if (!spec.y_label.empty()) {
        const double cx = 16, cy = (plot.top + plot.bottom) / 2;
        append_text(out, cx, cy, spec.y_label, font + " transform=\"rotate(-90 " + px(cx) + " " + px(cy) + ")\"");
    }
}

// Vertical dashed lines; captions are stacked down from the top so several marks stay legible,
// and flip to the left of their line near the right edge.
void append_x_marks(std::string &out, const Box &plot, const Axis &x, const PlotSpec &spec) {
    out += "<g stroke=\"#555555\" stroke-width=\"1.2\" stroke-dasharray=\"6 4\">\n";
    for (const auto &mark : spec.x_marks)
        if (plottable(mark.first, spec.log_x))
            append_line(out, x.pixel(mark.first), plot.top, x.pixel(mark.first), plot.bottom);
    out += "</g>\n<g font-size=\"" + fixed(kMarkFont, 0) + "\" fill=\"#333333\">\n";
    int row = 0;
    for (const auto &mark : spec.x_marks) {
        if (!plottable(mark.first, spec.log_x) || mark.second.empty()) continue;
        const double at = x.pixel(mark.first);
        const bool flip = at + 4 + text_width(mark.second, kMarkFont) > plot.right;
        append_text(out, flip ? at - 4 : at + 4, plot.top + 14 + 13 * row++, mark.second,
                    flip ? "text-anchor=\"end\"" : "");
    }
    out += "</g>\n";
}

// Horizontal dashed lines; captions right-aligned just above their line (below it at the top edge).
void append_y_marks(std::string &out, const Box &plot, const Axis &y, const PlotSpec &spec) {
    out += "<g stroke=\"#555555\" stroke-width=\"1.2\" stroke-dasharray=\"6 4\">\n";
    for (const auto &mark : spec.y_marks)
        if (plottable(mark.first, spec.log_y))
            append_line(out, plot.left, y.pixel(mark.first), plot.right, y.pixel(mark.first));
    out += "</g>\n<g font-size=\"" + fixed(kMarkFont, 0) + "\" fill=\"#333333\" text-anchor=\"end\">\n";
    for (const auto &mark : spec.y_marks) {
        if (!plottable(mark.first, spec.log_y) || mark.second.empty()) continue;
        const double at = y.pixel(mark.first);
        append_text(out, plot.right - 4, at - 4 - kMarkFont < plot.top ? at + 4 + kMarkFont : at - 4, mark.second, "");
    }
    out += "</g>\n";
}

void append_series_line(std::string &out, const VisibleSeries &series, const Axis &x, const Axis &y) {
    if (!series.source->connect || series.points.size() < 2) return;
    out += "<polyline fill=\"none\" stroke=\"" + std::string(series_colour(series.index)) +
           "\" stroke-width=\"1.8\" stroke-linejoin=\"round\" points=\"";
    for (std::size_t i = 0; i < series.points.size(); ++i) {
        if (i > 0) out += " ";
        out += px(x.pixel(series.points[i].x)) + "," + px(y.pixel(series.points[i].y));
    }
    out += "\"/>\n";
}

void append_series_markers(std::string &out, const VisibleSeries &series, const Axis &x, const Axis &y) {
    for (const PlotPoint &point : series.points)
        append_marker(out, series_shape(series.index), x.pixel(point.x), y.pixel(point.y), series_colour(series.index));
}

// Up and to the right of the marker, clear of it; flipped left near the right edge and below
// near the top, so labels stay inside the plot.
void append_point_label(std::string &out, const Box &plot, double at_x, double at_y, const std::string &label) {
    const double gap = kMarkerRadius + 3;
    const bool flip_x = at_x + gap + text_width(label, kPointLabelFont) > plot.right;
    const bool flip_y = at_y - gap - kPointLabelFont < plot.top;
    const double lx = flip_x ? at_x - gap : at_x + gap;
    const double ly = flip_y ? at_y + gap + kPointLabelFont : at_y - gap;
    append_text(out, lx, ly, label, flip_x ? "text-anchor=\"end\"" : "");
}

// Labels are drawn twice, first as a thick white outline, so they stay readable where they cross
// lines. Two copies rather than paint-order, which older renderers ignore (they would then paint
// the white outline over the glyphs).
void append_point_labels(std::string &out, const Box &plot, const std::vector<VisibleSeries> &visible, const Axis &x,
                         const Axis &y) {
    const std::string font = "font-size=\"" + fixed(kPointLabelFont, 0) + "\"";
    for (const bool halo : {true, false}) {
        out += halo ? "<g " + font +
                          " fill=\"#ffffff\" stroke=\"#ffffff\" stroke-width=\"3\" stroke-linejoin=\"round\">\n"
                    : "<g " + font + " fill=\"#333333\">\n";
        for (const VisibleSeries &series : visible)
            for (const PlotPoint &point : series.points)
                if (!point.label.empty())
                    append_point_label(out, plot, x.pixel(point.x), y.pixel(point.y), point.label);
        out += "</g>\n";
    }
}

void append_legend(std::string &out, const Box &legend, const std::vector<VisibleSeries> &visible) {
    if (visible.empty()) return;
    out += "<rect x=\"" + px(legend.left) + "\" y=\"" + px(legend.top) + "\" width=\"" +
           px(legend.right - legend.left) + "\" height=\"" + px(legend.bottom - legend.top) +
           "\" fill=\"#ffffff\" stroke=\"#999999\" stroke-width=\"1\"/>\n";
    for (std::size_t i = 0; i < visible.size(); ++i) {
        const VisibleSeries &series = visible[i];
        const double cy = legend.top + 5 + kLegendRow * (static_cast<double>(i) + 0.5);
        if (series.source->connect) {
            out += "<g stroke=\"" + std::string(series_colour(series.index)) + "\" stroke-width=\"1.8\">\n";
            append_line(out, legend.left + 8, cy, legend.left + 32, cy);
            out += "</g>\n";
        }
        append_marker(out, series_shape(series.index), legend.left + 20, cy, series_colour(series.index));
        append_text(out, legend.left + 40, cy + 4, legend_name(series),
                    "font-size=\"" + fixed(kLegendFont, 0) + "\" fill=\"#222222\"");
    }
}

void append_series(std::string &out, const Layout &layout, const std::vector<VisibleSeries> &visible, const Axis &x,
                   const Axis &y) {
    // Lines under all markers, markers under all labels: no series hides another's points.
    for (const VisibleSeries &series : visible) append_series_line(out, series, x, y);
    for (const VisibleSeries &series : visible) append_series_markers(out, series, x, y);
    append_point_labels(out, layout.plot, visible, x, y);
}

}  // namespace

std::string svg_plot(const PlotSpec &spec) {
    const double width = std::max(spec.width, kMinWidth);
    const double height = std::max(spec.height, kMinHeight);
    const std::vector<VisibleSeries> visible = visible_series(spec);
    std::string out;

    if (!has_points(visible)) {
        const Layout layout{width, height, {0, 0, width, height}, {0, 0, 0, 0}};
        append_document_start(out, layout, spec.title);
        append_title(out, layout, spec.title);
        append_no_data(out, layout);
        append_document_end(out);
        return out;
    }

    const Span x_span = padded(data_span(visible, &PlotPoint::x, spec.x_marks, spec.log_x), spec.log_x);
    const Span y_span = padded(data_span(visible, &PlotPoint::y, spec.y_marks, spec.log_y), spec.log_y);
    // y first: its ticks set the left margin, which sets the length the x labels must fit in.
    const auto [top, bottom] = plot_rows(height, spec);
    const std::vector<Tick> y_ticks = axis_ticks(Axis{y_span, spec.log_y, bottom, top}, false);
    const Layout layout = make_layout(width, height, spec, y_ticks, visible);
    const Box &plot = layout.plot;
    const Axis x{x_span, spec.log_x, plot.left, plot.right};
    const Axis y{y_span, spec.log_y, plot.bottom, plot.top};  // pixel y grows downwards
    const std::vector<Tick> x_ticks = axis_ticks(x, true);

    append_document_start(out, layout, spec.title);
    append_grid(out, plot, x, x_ticks, y, y_ticks);
    append_frame(out, plot);
    append_x_ticks(out, plot, x, x_ticks);
    append_y_ticks(out, plot, y, y_ticks);
    append_x_marks(out, plot, x, spec);
    append_y_marks(out, plot, y, spec);
    append_series(out, layout, visible, x, y);
    append_legend(out, layout.legend, visible);
    append_axis_labels(out, layout, spec);
    append_title(out, layout, spec.title);
    append_document_end(out);
    return out;
}

void write_svg_plot(const std::string &path, const PlotSpec &spec) {
    const std::string document = svg_plot(spec);
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    if (!file) throw std::runtime_error(path + ": cannot open for writing");
    file.write(document.data(), static_cast<std::streamsize>(document.size()));
    file.close();
    if (!file) throw std::runtime_error(path + ": cannot write SVG plot");
}

}  // namespace drr::report
