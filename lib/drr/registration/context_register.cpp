// SPDX-License-Identifier: Apache-2.0
// Registration in a context: checks, the cost of a pose (its DRRs against the radiographs) and
// the search.
#include <cmath>

#include "drr/common/context.hpp"
#include "drr/common/geometry.hpp"
#include "drr/registration/binning.hpp"
#include "drr/registration/firmness.hpp"
#include "drr/registration/nelder_mead.hpp"
#include "drr/registration/registration.hpp"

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
    if (p.optimizer != Optimizer::best_neighbour && p.optimizer != Optimizer::nelder_mead) return Status::argument;
    if (p.levels < 1 || p.levels > max_register_levels) return Status::argument;
    if (p.max_evaluations < 1) return Status::argument;
    if (p.firmness && p.max_evaluations <= firmness_evaluations) return Status::argument;
    if (!std::isfinite(p.max_seconds)) return Status::not_finite;
    if (p.max_seconds < 0.0 || (p.max_seconds > 0.0 && p.clock == nullptr)) return Status::argument;
    if (!std::isfinite(p.min_similarity)) return Status::not_finite;
    if (p.coarse_method == Method::none) return Status::ok;
    if (p.coarse_method != Method::siddon && p.coarse_method != Method::trilinear) return Status::argument;
    for (int k = 0; k < pose_parameters; ++k) {
        if (!std::isfinite(p.coarse_bounds.lo[k]) || !std::isfinite(p.coarse_bounds.hi[k])) return Status::not_finite;
        if (!(p.coarse_bounds.lo[k] <= p.coarse_bounds.hi[k])) return Status::argument;
    }
    for (const double *x : {p.coarse_bounds.lo, p.coarse_bounds.hi}) {
        const Status status = check_pose(pose_of(x));
        if (status != Status::ok) return status;
    }
    // The stage leaves the search at least one evaluation (and the probes theirs).
    const int search_budget = p.max_evaluations - (p.firmness ? firmness_evaluations : 0);
    if (p.coarse_max_evaluations < 1 || p.coarse_max_evaluations >= search_budget) return Status::argument;
    return Status::ok;
}

double Context::tissue_radius_mm() const {
    // In the grid frame, where the tissue is a box: turning it keeps the distances.
    double low[3], high[3];
    box_in_mm(grid_, tissue_.empty() ? grid_.whole() : tissue_, low, high);
    const Vec3 isocenter_grid = point_in_grid(grid_, isocenter());
    double mean_square = 0.0;
    for (int a = 0; a < 3; ++a) {
        // E[x^2] of x uniform on [l, h], about the isocentre.
        const double l = low[a] - isocenter_grid[a], h = high[a] - isocenter_grid[a];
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
    if (p.coarse_method != Method::none) {
        status = check_method(p.coarse_method);
        if (status != Status::ok) return status;
    }
    if (p.measure == Measure::mutual_information && config_.histogram_bins == 0) return Status::unsupported;
    // A binned measure is not smooth at the probes' scale: its curvatures would be noise.
    if (p.measure == Measure::mutual_information && p.firmness) return Status::unsupported;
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
    // The last refusal, before any work in the context's buffers: a failing call changes nothing.
    const double started = p.clock ? p.clock(p.clock_user) : 0.0;
    if (!std::isfinite(started)) return Status::not_finite;  // a clock that cannot tell the time

    SimilarityWorkspace ws;
    ws.band_sums = at<double>(layout_.band_sums);
    ws.histograms = layout_.histograms == 0 ? nullptr : at<std::uint32_t>(layout_.histograms);
    ws.bins = config_.histogram_bins;

    // Level 0 is the caller's radiographs; level l >= 1 bins level l - 1 2 x 2 into the context's
    // coarse buffers (view v's levels at offsets sized for max_cols x max_rows).
    const std::size_t plane = std::size_t(config_.max_cols) * std::size_t(config_.max_rows);
    const std::size_t coarse = coarse_pixels(config_.max_cols, config_.max_rows);
    const auto coarse_at = [&](int v, int l) {
        return std::size_t(v) * coarse + coarse_level_offset(config_.max_cols, config_.max_rows, l);
    };
    float *const coarse_images = at<float>(layout_.coarse_radiographs);
    std::uint8_t *const coarse_masks = at<std::uint8_t>(layout_.coarse_masks);
    const auto level_image = [&](int v, int l) -> const float * {
        return l == 0 ? p.radiographs[v] : coarse_images + coarse_at(v, l);
    };
    const auto level_mask = [&](int v, int l) -> const std::uint8_t * {
        if (p.masks == nullptr || p.masks[v] == nullptr) return nullptr;
        return l == 0 ? p.masks[v] : coarse_masks + coarse_at(v, l);
    };
    const auto level_imager = [&](int v, int l) {
        ViewDesc imager = views()[v];
        for (int i = 0; i < l && i < max_register_levels; ++i) imager = binned_imager(imager);
        return imager;
    };
    const auto level_fits = [&](int l) {
        for (int v = 0; v < p.views; ++v)
            if ((views()[v].cols >> l) < min_level_pixels || (views()[v].rows >> l) < min_level_pixels) return false;
        return true;
    };
    int levels = 1;
    while (levels < p.levels && level_fits(levels)) ++levels;
    for (int l = 1; l < levels; ++l)
        for (int v = 0; v < p.views; ++v) {
            const ViewDesc finer = level_imager(v, l - 1);
            bin_image(level_image(v, l - 1), level_mask(v, l - 1), finer.cols, finer.rows,
                      coarse_images + coarse_at(v, l), coarse_masks + coarse_at(v, l));
        }
    // Gradient correlation: each radiograph's Sobel derivatives once per level, not once per evaluation.
    const bool cached = p.measure == Measure::gradient_correlation;
    const auto level_gradients = [&](int v, int l) {
        float *view_gradients = at<float>(layout_.radiograph_gradients) + std::size_t(v) * 2 * (plane + coarse);
        return l == 0 ? view_gradients
                      : view_gradients + 2 * (plane + coarse_level_offset(config_.max_cols, config_.max_rows, l));
    };
    if (cached)
        for (int l = 0; l < levels; ++l)
            for (int v = 0; v < p.views; ++v) {
                const ViewDesc imager = level_imager(v, l);
                float *gx = level_gradients(v, l);
                sobel_image(level_image(v, l), imager.cols, imager.rows, gx,
                            gx + std::size_t(imager.cols) * std::size_t(imager.rows));
            }
    const auto image_pair = [&](int v, int l, const float *drr) {
        const ViewDesc imager = level_imager(v, l);
        ImagePair pair{drr, level_image(v, l), level_mask(v, l), imager.cols, imager.rows};
        if (cached) pair.b_gradients = level_gradients(v, l);
        return pair;
    };
    RegisterResult result;

    // A radiograph without contrast (blank, saturated) matches every pose alike. A binned level
    // without it (contrast only in single pixels) is left out, with the levels above it.
    for (int l = 0; l < levels; ++l) {
        bool contrast = true;
        for (int v = 0; v < p.views && contrast; ++v) {
            double self;
            contrast = similarity(p.measure, image_pair(v, l, level_image(v, l)), ws, config_.threads, &self);
        }
        if (contrast) continue;
        if (l > 0) {
            levels = l;
            break;
        }
        result.pose = start;
        result.outcome = RegisterOutcome::degenerate;
        result.doubts = doubt_outcome;
        result.seconds = p.clock ? p.clock(p.clock_user) - started : 0.0;
        *out = result;
        return Status::ok;
    }
    result.levels = levels;

    int drrs = 0, level = levels - 1;
    Method method = p.method;  // the coarse stage renders with its own
    const auto cost = [&](const double x[pose_parameters], double *c) {
        const Pose pose = pose_of(x);
        double sum = 0.0;
        for (int v = 0; v < p.views; ++v) {
            float *drr = drr_image(v);
            ++drrs;
            if (draw(v, level_imager(v, level), method, pose, drr) != Status::ok) return false;  // out of the slab
            double s;
            if (!similarity(p.measure, image_pair(v, level, drr), ws, config_.threads, &s)) return false;
            sum += s;
        }
        *c = -sum / double(p.views);
        return true;
    };
    const auto keep_going = [&] { return p.max_seconds <= 0.0 || p.clock(p.clock_user) - started < p.max_seconds; };

    // Coarse to fine: level l ends at final steps 4^l times the caller's (a binned pixel is twice
    // as wide, the position it gives about four times as coarse as the final one), and the next
    // level starts at the steps the one before ended at, from its pose.
    double x[pose_parameters] = {start.rx_deg, start.ry_deg, start.rz_deg, start.tx_mm, start.ty_mm, start.tz_mm};
    SearchResult found{};
    found.stop = SearchStop::converged;
    // The probes' evaluations are kept back: a search that spends its budget (one view, a long
    // flat valley) is the one whose weak directions matter most.
    const int search_budget = p.max_evaluations - (p.firmness ? firmness_evaluations : 0);
    int used = 0;
    const auto level_steps = [&](int l, bool first) {
        const double scale = double(1 << (2 * l));
        PoseSteps steps;
        for (int k = 0; k < pose_parameters; ++k) {
            steps.final[k] = std::fmin(p.steps.initial[k], p.steps.final[k] * scale);
            steps.initial[k] = first ? p.steps.initial[k] : std::fmin(p.steps.initial[k], p.steps.final[k] * scale * 4.0);
        }
        return steps;
    };
    const auto search = [&](const PoseBounds &bounds, const PoseSteps &steps, int budget) {
        return p.optimizer == Optimizer::nelder_mead ? nelder_mead_search(cost, keep_going, x, bounds, steps, budget)
                                                     : best_neighbour_search(cost, keep_going, x, bounds, steps, budget);
    };
    // The coarse stage: the coarsest level with the coarse method inside the wider bounds; the
    // search then starts from its pose (clamped into the caller's bounds) at the steps the next
    // level would start at.
    const bool staged = p.coarse_method != Method::none;
    bool stopped = false;
    int beyond[pose_parameters] = {0, 0, 0, 0, 0, 0};  // the stage's pose below (-1) or above (+1) the bounds
    if (staged) {
        method = p.coarse_method;
        found = search(p.coarse_bounds, level_steps(level, true), p.coarse_max_evaluations);
        method = p.method;
        used += found.evaluations;
        result.stage_evaluations = found.evaluations;
        if (level > 0) result.coarse_evaluations += found.evaluations;
        // A start outside what the stage can render, or a clock that ran out, ends the call here.
        stopped = found.stop == SearchStop::undefined_start || found.stop == SearchStop::stopped;
        for (int k = 0; k < pose_parameters; ++k) {
            x[k] = found.x[k];
            beyond[k] = x[k] < p.bounds.lo[k] ? -1 : x[k] > p.bounds.hi[k] ? 1 : 0;
        }
    }
    for (level = levels - 1; !stopped; --level) {
        const PoseSteps steps = level_steps(level, level == levels - 1 && !staged);
        found = search(p.bounds, steps, search_budget - used);
        used += found.evaluations;
        if (level > 0) result.coarse_evaluations += found.evaluations;
        if (found.stop != SearchStop::converged || level == 0) break;
        if (used >= search_budget) {
            // Nothing left for the finer levels: the pose, similarity and bounds of this level stand.
            found.stop = SearchStop::evaluation_budget;
            break;
        }
        for (int k = 0; k < pose_parameters; ++k) x[k] = found.x[k];
    }
    result.level = level;

    // A start without a defined cost leaves the pose as the caller gave it.
    result.pose = found.stop == SearchStop::undefined_start ? start : pose_of(found.x);
    result.evaluations = used;
    for (int k = 0; k < pose_parameters; ++k) {
        if (!found.at_bound[k]) continue;
        result.at_bound |= 1u << k;
        // The stage found the pose beyond this bound and the search pressed against it: the
        // truth may lie out there, beyond what the search (a slab) covers.
        const int side = found.x[k] < 0.5 * (p.bounds.lo[k] + p.bounds.hi[k]) ? -1 : 1;
        if (!stopped && beyond[k] == side) result.doubts |= doubt_beyond_search;
    }
    switch (found.stop) {
        case SearchStop::undefined_start: result.outcome = RegisterOutcome::degenerate; break;
        case SearchStop::evaluation_budget: result.outcome = RegisterOutcome::evaluation_budget; break;
        case SearchStop::stopped: result.outcome = RegisterOutcome::time_budget; break;
        case SearchStop::converged:
            result.outcome = result.at_bound != 0 ? RegisterOutcome::at_bound : RegisterOutcome::converged;
            break;
    }
    result.similarity = found.stop == SearchStop::undefined_start ? 0.0 : -found.cost;
    // At the pose found at full resolution, converged or out of evaluations, with time left.
    if (p.firmness && level == 0 &&
        (found.stop == SearchStop::converged || found.stop == SearchStop::evaluation_budget) && keep_going()) {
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
    if (result.outcome != RegisterOutcome::converged) result.doubts |= doubt_outcome;
    if (p.min_similarity != 0.0 && !(result.similarity >= p.min_similarity)) result.doubts |= doubt_similarity;
    result.drrs = drrs;
    result.seconds = p.clock ? p.clock(p.clock_user) - started : 0.0;
    *out = result;
    return Status::ok;
}

}  // namespace drr
