// Registration in a context: checks, the cost of a pose (its DRRs against the radiographs) and
// the search.
#include <cmath>

#include "context.hpp"
#include "firmness.hpp"
#include "geometry.hpp"
#include "registration.hpp"

namespace drr {
namespace {

Pose pose_of(const double x[pose_parameters]) { return Pose{x[0], x[1], x[2], x[3], x[4], x[5]}; }

}  // namespace

Status check_register_params(const RegisterParams &p) {
    if (p.measure != Measure::ncc && p.measure != Measure::gradient_correlation &&
        p.measure != Measure::mutual_information)
        return Status::argument;
    if (p.radiographs == nullptr || p.views < 1) return Status::argument;
    for (int k = 0; k < pose_parameters; ++k) {
        const double values[4] = {p.bounds.lo[k], p.bounds.hi[k], p.steps.initial[k], p.steps.final[k]};
        for (double x : values)
            if (!std::isfinite(x)) return Status::not_finite;
        if (!(p.bounds.lo[k] <= p.bounds.hi[k])) return Status::argument;
        if (!(p.steps.final[k] > 0.0) || !(p.steps.initial[k] >= p.steps.final[k])) return Status::argument;
    }
    // The bounds are poses the search may try: within the limits drr_render() takes.
    for (const double *x : {p.bounds.lo, p.bounds.hi}) {
        const Status status = check_pose(pose_of(x));
        if (status != Status::ok) return status;
    }
    if (p.max_evaluations < 1) return Status::argument;
    if (!std::isfinite(p.max_seconds)) return Status::not_finite;
    if (p.max_seconds < 0.0 || (p.max_seconds > 0.0 && p.clock == nullptr)) return Status::argument;
    return Status::ok;
}

double Context::tissue_radius_mm() const {
    double low[3], high[3];
    box_in_mm(grid_, tissue_.empty() ? grid_.whole() : tissue_, low, high);
    double mean_square = 0.0;
    for (int a = 0; a < 3; ++a) {
        // E[x^2] of x uniform on [l, h], about the isocentre.
        const double l = low[a] - isocenter_ct_mm_[a], h = high[a] - isocenter_ct_mm_[a];
        mean_square += (l * l + l * h + h * h) / 3.0;
    }
    return std::sqrt(mean_square);
}

Status Context::register_pose(const RegisterParams &p, const Pose &start, RegisterResult *out) {
    if (out == nullptr) return Status::argument;
    if ((config_.features & feature_registration) == 0) return Status::unsupported;
    Status status = check_register_params(p);
    if (status != Status::ok) return status;
    if (p.views > config_.max_views) return Status::capacity;
    status = check_method(p.method);
    if (status != Status::ok) return status;
    if (p.measure == Measure::mutual_information && config_.histogram_bins == 0) return Status::unsupported;
    status = check_pose(start);
    if (status != Status::ok) return status;
    if (!has_volume_) return Status::state;
    for (int v = 0; v < p.views; ++v) {
        if (p.radiographs[v] == nullptr) return Status::argument;
        if (!view_is_set(v)) return Status::state;
        if (p.method == Method::lightfield && slabs()[v].state != SlabSlot::State::attached) return Status::state;
    }
    // Every pixel finite, masked out or not (a Sobel stencil reads past its pixel): a NaN would
    // turn a similarity, or a histogram bin, into garbage.
    for (int v = 0; v < p.views; ++v) {
        const std::size_t pixels = std::size_t(views()[v].cols) * std::size_t(views()[v].rows);
        for (std::size_t i = 0; i < pixels; ++i)
            if (!std::isfinite(p.radiographs[v][i])) return Status::not_finite;
    }

    SimilarityWorkspace ws;
    ws.band_sums = reinterpret_cast<double *>(reinterpret_cast<char *>(this) + layout_.band_sums);
    ws.histograms = layout_.histograms == 0
                        ? nullptr
                        : reinterpret_cast<std::uint32_t *>(reinterpret_cast<char *>(this) + layout_.histograms);
    ws.bins = config_.histogram_bins;
    // Gradient correlation: each radiograph's Sobel derivatives once, not once per evaluation.
    const std::size_t plane = std::size_t(config_.max_cols) * std::size_t(config_.max_rows);
    float *gradients = reinterpret_cast<float *>(reinterpret_cast<char *>(this) + layout_.radiograph_gradients);
    const bool cached = p.measure == Measure::gradient_correlation;
    if (cached)
        for (int v = 0; v < p.views; ++v) {
            const ViewDesc &view = views()[v];
            float *gx = gradients + std::size_t(2 * v) * plane;
            sobel_image(p.radiographs[v], view.cols, view.rows, gx,
                        gx + std::size_t(view.cols) * std::size_t(view.rows));
        }
    const auto image_pair = [&](int v, const float *drr) {
        const ViewDesc &view = views()[v];
        ImagePair pair{drr, p.radiographs[v], p.masks ? p.masks[v] : nullptr, view.cols, view.rows};
        if (cached) pair.b_gradients = gradients + std::size_t(2 * v) * plane;
        return pair;
    };
    const double started = p.clock ? p.clock(p.clock_user) : 0.0;
    if (!std::isfinite(started)) return Status::not_finite;  // a clock that cannot tell the time
    RegisterResult result;

    // A radiograph without contrast (blank, saturated) matches every pose alike.
    for (int v = 0; v < p.views; ++v) {
        double self;
        if (!similarity(p.measure, image_pair(v, p.radiographs[v]), ws, config_.threads, &self)) {
            result.pose = start;
            result.outcome = RegisterOutcome::degenerate;
            result.seconds = p.clock ? p.clock(p.clock_user) - started : 0.0;
            *out = result;
            return Status::ok;
        }
    }

    int drrs = 0;
    const auto cost = [&](const double x[pose_parameters], double *c) {
        const Pose pose = pose_of(x);
        double sum = 0.0;
        for (int v = 0; v < p.views; ++v) {
            float *drr = drr_image(v);
            ++drrs;
            if (draw(v, p.method, pose, drr) != Status::ok) return false;  // out of the slab's range
            double s;
            if (!similarity(p.measure, image_pair(v, drr), ws, config_.threads, &s)) return false;
            sum += s;
        }
        *c = -sum / double(p.views);
        return true;
    };
    const auto keep_going = [&] { return p.max_seconds <= 0.0 || p.clock(p.clock_user) - started < p.max_seconds; };
    const double x0[pose_parameters] = {start.rx_deg, start.ry_deg, start.rz_deg,
                                        start.tx_mm,  start.ty_mm,  start.tz_mm};
    const SearchResult found = best_neighbour_search(cost, keep_going, x0, p.bounds, p.steps, p.max_evaluations);

    // A start without a defined cost leaves the pose as the caller gave it.
    result.pose = found.stop == SearchStop::undefined_start ? start : pose_of(found.x);
    result.evaluations = found.evaluations;
    for (int k = 0; k < pose_parameters; ++k)
        if (found.at_bound[k]) result.at_bound |= 1u << k;
    switch (found.stop) {
        case SearchStop::undefined_start: result.outcome = RegisterOutcome::degenerate; break;
        case SearchStop::evaluation_budget: result.outcome = RegisterOutcome::evaluation_budget; break;
        case SearchStop::stopped: result.outcome = RegisterOutcome::time_budget; break;
        case SearchStop::converged:
            result.outcome = result.at_bound != 0 ? RegisterOutcome::at_bound : RegisterOutcome::converged;
            break;
    }
    result.similarity = found.stop == SearchStop::undefined_start ? 0.0 : -found.cost;
    // Only after convergence, with room in both budgets. Not for mutual information: a binned
    // measure is not smooth at the probes' scale, its curvatures would be noise.
    if (found.stop == SearchStop::converged && found.evaluations + firmness_evaluations <= p.max_evaluations &&
        p.measure != Measure::mutual_information && keep_going()) {
        double step[pose_parameters], mm_per_unit[pose_parameters];
        const double mm_per_degree = tissue_radius_mm() * (M_PI / 180.0);
        for (int k = 0; k < pose_parameters; ++k) {
            // Small probes (0.25 mm, 0.125 degrees by default): the cost is quadratic only well
            // inside a voxel, and a cross term measured beyond that hides a flat direction.
            step[k] = p.steps.initial[k] / 16.0;
            mm_per_unit[k] = k < 3 ? mm_per_degree : 1.0;
        }
        const Firmness firm = measure_firmness(cost, found.x, found.cost, p.bounds, step, mm_per_unit);
        result.evaluations += firm.evaluations;
        result.probed = true;
        for (int k = 0; k < pose_parameters; ++k) {
            result.firmness[k] = firm.diagonal[k];
            result.weakest_direction[k] = firm.weakest_direction[k];
        }
        result.weakest_firmness = firm.weakest;
        result.weak = firm.weak;
    }
    result.drrs = drrs;
    result.seconds = p.clock ? p.clock(p.clock_user) - started : 0.0;
    *out = result;
    return Status::ok;
}

}  // namespace drr
