// SPDX-License-Identifier: Apache-2.0
#pragma once
// 2D/3D registration of one context: the pose whose DRRs of views 0 .. views-1 match the given
// radiographs best (the mean of the views' similarities), found by a bounded search
// (best-neighbour or Nelder-Mead) inside the caller's bounds, coarse to fine over binned images,
// within an evaluation and a wall-time budget. The DRRs and binned radiographs live in the
// context's registration buffers; nothing is allocated.
#include <cstddef>
#include <cstdint>

#include "drr/common/types.hpp"
#include "drr/registration/optimizer.hpp"
#include "drr/registration/similarity.hpp"

namespace drr {

enum class RegisterOutcome : std::int32_t {
    converged = 1,          // the steps fell below their final sizes inside the bounds
    evaluation_budget = 2,  // max_evaluations poses were tried
    time_budget = 3,        // max_seconds passed (by the caller's clock)
    at_bound = 4,           // converged with a parameter on a bound of the search space
    degenerate = 5,         // a radiograph without contrast, or no defined similarity at the start pose
};

enum class Optimizer : std::int32_t { best_neighbour = 1, nelder_mead = 2 };

// Why a registration's pose should not be trusted (RegisterResult::doubts; drr.h DRR_DOUBT_*).
enum Doubt : std::uint32_t {
    doubt_outcome = 1u << 0,        // it did not converge inside the bounds (budget, time, bound, degenerate)
    doubt_similarity = 1u << 1,     // its similarity is below the caller's min_similarity
    doubt_beyond_search = 1u << 2,  // the coarse stage ended beyond a bound the search then ended on
};

// Resolution levels of coarse-to-fine registration: level l bins 2^l x 2^l pixels (level 0 the
// full images). A level runs only while every view keeps at least min_level_pixels a side.
inline constexpr int max_register_levels = 3;
inline constexpr int min_level_pixels = 16;

// Pixels of the binned levels 1 .. max_register_levels-1 of a cols x rows image together
// (each level floor(cols / 2^l) x floor(rows / 2^l)), and where level l starts among them.
inline std::size_t coarse_level_offset(int cols, int rows, int level) {
    std::size_t offset = 0;
    for (int l = 1; l < level && l < max_register_levels; ++l)
        offset += std::size_t(cols >> l) * std::size_t(rows >> l);
    return offset;
}
inline std::size_t coarse_pixels(int cols, int rows) { return coarse_level_offset(cols, rows, max_register_levels); }

struct RegisterParams {
    Measure measure = Measure::ncc;
    Method method = Method::siddon;
    int views = 1;                               // views 0 .. views-1
    const float *const *radiographs = nullptr;   // per view, cols x rows floats
    const std::uint8_t *const *masks = nullptr;  // nullptr, or per view nullptr / cols x rows (nonzero: use)
    PoseBounds bounds{};
    PoseSteps steps{};
    Optimizer optimizer = Optimizer::best_neighbour;
    int levels = 1;                         // 1 .. max_register_levels: coarse to fine from level levels-1
    bool firmness = false;                  // keep firmness_evaluations of the budget to measure how firmly
                                            // the pose is held (not with mutual information)
    int max_evaluations = 0;                // poses; each costs `views` DRRs
    // A coarse stage before the search: on the coarsest level, rendered with coarse_method (a ray
    // caster, so that a light-field registration may start beyond its slabs' coverage), inside
    // coarse_bounds, with at most coarse_max_evaluations of max_evaluations. None when
    // coarse_method is Method::none.
    Method coarse_method = Method::none;
    PoseBounds coarse_bounds{};
    int coarse_max_evaluations = 0;
    // The similarity below which the pose is doubted (what the caller's own images give at the
    // truth, less a margin); 0: not checked.
    double min_similarity = 0.0;
    double max_seconds = 0.0;               // 0: no time budget
    double (*clock)(void *user) = nullptr;  // the caller's clock in seconds (needed for max_seconds)
    void *clock_user = nullptr;
};

struct RegisterResult {
    Pose pose{};
    double similarity = 0.0;     // the mean similarity of the views at `pose`
    int evaluations = 0;         // poses evaluated, at every level
    int coarse_evaluations = 0;  // of which on binned images (levels >= 1)
    int stage_evaluations = 0;   // of which in the coarse stage
    int levels = 0;              // levels planned: fewer than asked when the images are too small or a binned one flat
                                 // (0 when a radiograph has no contrast)
    int level = 0;               // the level the search ended on: 0 unless a budget stopped it on binned images
                                 // (similarity is measured there)
    int drrs = 0;                // DRRs rendered
    double seconds = 0.0;        // by the caller's clock; 0 without one
    RegisterOutcome outcome = RegisterOutcome::converged;
    std::uint32_t at_bound = 0;  // bit k: parameter k (rx, ry, rz, tx, ty, tz) ended within a final step of a bound
    // How firmly the radiographs hold the pose (firmness.hpp): measured with the
    // firmness_evaluations kept for it (probed) when asked for, unless the time budget ran out or
    // the input was degenerate; else all 0.
    bool probed = false;
    double firmness[pose_parameters] = {0, 0, 0, 0, 0, 0};  // curvature along each parameter, per mm^2
    double weakest_firmness = 0.0;                          // smallest over all directions
    double weakest_direction[pose_parameters] = {0, 0, 0, 0, 0, 0};
    std::uint32_t weak = 0;  // bit k: parameter k takes part in a weakly constrained direction
    std::uint32_t doubts = 0;  // Doubt bits: 0 when nothing speaks against the pose
};

// Status::ok unless the parameters themselves are bad (see Context::register_pose).
Status check_register_params(const RegisterParams &params);

}  // namespace drr
