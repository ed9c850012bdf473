// SPDX-License-Identifier: Apache-2.0
#include "common/slab_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/parse.hpp"
#include "common/slab_accuracy.hpp"
#include "common/slab_file.hpp"

namespace drr::tools {

bool meets_target(const drr_slab_accuracy &a, const SlabTarget &target) {
    if (target.psnr_db > 0.0 && !(a.psnr_median_db >= target.psnr_db)) return false;
    if (target.worst_psnr_db > 0.0 && !(a.psnr_worst_db >= target.worst_psnr_db)) return false;
    if (target.max_error > 0.0 && !(a.max_abs_error <= target.max_error)) return false;
    return true;
}

SlabPilot::SlabPilot(SlabBuilder &builder, int view, std::vector<drr_pose> poses, unsigned seed)
    : builder_(builder), view_(view), poses_(std::move(poses)), seed_(seed), exact_(poses_.size()) {
    if (poses_.empty()) throw std::invalid_argument("slab pilot: no poses");
    for (std::size_t p = 0; p < poses_.size(); ++p)
        builder_.session.render(view_, DRR_METHOD_SIDDON, poses_[p], exact_[p]);
}

drr_slab_accuracy SlabPilot::measure(double focal_mm, double image_mm, int32_t value_type, Progress *progress) {
    drr_context *ctx = builder_.session.context();
    std::vector<std::vector<float>> light(poses_.size());
    for (std::size_t p = 0; p < poses_.size(); ++p) {
        const drr_pose &pose = poses_[p];
        const drr_search_space point = {{pose.rx_deg, pose.ry_deg, pose.rz_deg, pose.tx_mm, pose.ty_mm, pose.tz_mm},
                                        {pose.rx_deg, pose.ry_deg, pose.rz_deg, pose.tx_mm, pose.ty_mm, pose.tz_mm}};
        drr_slab_info info;
        check(drr_slab_plan(ctx, view_, &point, focal_mm, image_mm, value_type, &info), "drr_slab_plan (pilot)");
        const std::uint64_t slices = std::uint64_t(info.u.count) * std::uint64_t(info.v.count);
        const std::vector<float> samples = build_slices(builder_, info, 0, slices, nullptr);
        const std::vector<unsigned char> payload = encode_payload(samples, &info);
        const SlabBlob blob = make_slab_blob(info, payload.data());
        check(drr_attach_slab(ctx, view_, blob.data(), blob.size()), "drr_attach_slab (pilot)");
        builder_.session.render(view_, DRR_METHOD_LIGHTFIELD, pose, light[p]);
        check(drr_detach_slab(ctx, view_), "drr_detach_slab (pilot)");
        if (progress != nullptr) progress->advance(1);
    }
    const drr_view &v = builder_.session.view(view_);
    return accuracy_of_images(light, exact_, v.cols, v.rows, seed_);
}

const std::vector<double> &planner_focal_spacings() {
    static const std::vector<double> spacings = {20, 15, 10, 7, 5};
    return spacings;
}

const std::vector<double> &planner_image_spacings() {
    static const std::vector<double> spacings = {2, 1.5, 1.2, 1, 0.85, 0.75, 0.6, 0.5, 0.4, 0.3};
    return spacings;
}

namespace {

// How close a measured trial comes to the target: its smallest margin in dB over the targets set
// (negative where it misses; an error ratio counts as 20 log10 of it). Larger is closer.
double closeness(const SamplingTrial &t, const SlabTarget &target) {
    double margin = std::numeric_limits<double>::infinity();
    if (target.psnr_db > 0.0) margin = std::min(margin, t.predicted.psnr_median_db - target.psnr_db);
    if (target.worst_psnr_db > 0.0) margin = std::min(margin, t.predicted.psnr_worst_db - target.worst_psnr_db);
    if (target.max_error > 0.0)
        margin = std::min(margin, 20.0 * std::log10(target.max_error / std::max(t.predicted.max_abs_error, 1e-300)));
    return margin;
}

}  // namespace

SamplingPlan plan_sampling(SlabBuilder &builder, int view, const SlabTarget &target, std::uint64_t max_bytes,
                           SlabPilot &pilot) {
    if (!(target.psnr_db > 0.0 || target.worst_psnr_db > 0.0 || target.max_error > 0.0)) throw std::invalid_argument("plan_sampling: no target");
    SamplingPlan plan;
    const int32_t type = builder.scene.slab.value_type;
    std::uint64_t fewest_meeting = max_bytes;  // bytes of the smallest slab found to meet the target
    for (const double focal : planner_focal_spacings()) {
        // This focal spacing's image spacings whose whole slab fits, coarse to fine; one that
        // takes as many bytes as a slab already found to meet the target cannot be chosen.
        std::vector<SamplingTrial> fitting;
        for (const double image : planner_image_spacings()) {
            SamplingTrial t;
            t.focal_mm = focal;
            t.image_mm = image;
            drr_slab_info info;
            const drr_status status = drr_slab_plan(builder.session.context(), view, &builder.scene.search, focal,
                                                    image, type, &info);
            if (status == DRR_ERR_ARGUMENT) continue;  // too many samples to plan at all
            check(status, "drr_slab_plan");
            t.file_bytes = info.payload_bytes + DRR_SLAB_HEADER_BYTES;
            const bool could_win = plan.found ? t.file_bytes < fewest_meeting : t.file_bytes <= max_bytes;
            if (could_win) fitting.push_back(t);
            else plan.trials.push_back(t);
        }
        // Bisection for the coarsest that meets the target.
        std::size_t lo = 0, hi = fitting.size();
        while (lo < hi) {
            const std::size_t mid = (lo + hi) / 2;
            SamplingTrial &t = fitting[mid];
            Progress progress(format("pilot %g / %g mm", t.focal_mm, t.image_mm), pilot.poses(), "poses");
            t.predicted = pilot.measure(t.focal_mm, t.image_mm, type, &progress);
            progress.finish();
            t.measured = true;
            t.meets = meets_target(t.predicted, target);
            if (t.meets) {
                hi = mid;
                if (!plan.found || t.file_bytes < plan.chosen.file_bytes) {
                    plan.found = true;
                    plan.chosen = t;
                    fewest_meeting = t.file_bytes;
                }
            } else {
                lo = mid + 1;
                if (!plan.found && (!plan.chosen.measured || closeness(t, target) > closeness(plan.chosen, target)))
                    plan.chosen = t;
            }
        }
        for (const SamplingTrial &t : fitting) plan.trials.push_back(t);
    }
    if (!plan.chosen.measured)  // nothing fitted: the smallest slab tried says by how much
        for (const SamplingTrial &t : plan.trials)
            if (plan.chosen.file_bytes == 0 || t.file_bytes < plan.chosen.file_bytes) plan.chosen = t;
    return plan;
}

}  // namespace drr::tools
