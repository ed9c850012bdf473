#pragma once
// 2D/3D registration of one context: the pose whose DRRs of views 0 .. views-1 match the given
// radiographs best (the mean of the views' similarities), found by the bounded best-neighbour
// search inside the caller's bounds, within an evaluation and a wall-time budget. The DRRs live
// in the context's registration buffers; nothing is allocated.
#include <cstdint>

#include "optimizer.hpp"
#include "similarity.hpp"
#include "types.hpp"

namespace drr {

enum class RegisterOutcome : std::int32_t {
    converged = 1,          // the steps fell below their final sizes inside the bounds
    evaluation_budget = 2,  // max_evaluations poses were tried
    time_budget = 3,        // max_seconds passed (by the caller's clock)
    at_bound = 4,           // converged with a parameter on a bound of the search space
    degenerate = 5,         // a radiograph without contrast, or no defined similarity at the start pose
};

struct RegisterParams {
    Measure measure = Measure::ncc;
    Method method = Method::siddon;
    int views = 1;                               // views 0 .. views-1
    const float *const *radiographs = nullptr;   // per view, cols x rows floats
    const std::uint8_t *const *masks = nullptr;  // nullptr, or per view nullptr / cols x rows (nonzero: use)
    PoseBounds bounds{};
    PoseSteps steps{};
    int max_evaluations = 0;                // poses; each costs `views` DRRs
    double max_seconds = 0.0;               // 0: no time budget
    double (*clock)(void *user) = nullptr;  // the caller's clock in seconds (needed for max_seconds)
    void *clock_user = nullptr;
};

struct RegisterResult {
    Pose pose{};
    double similarity = 0.0;  // the mean similarity of the views at `pose`
    int evaluations = 0;      // poses evaluated
    int drrs = 0;             // DRRs rendered
    double seconds = 0.0;     // by the caller's clock; 0 without one
    RegisterOutcome outcome = RegisterOutcome::converged;
    std::uint32_t at_bound = 0;  // bit k: parameter k (rx, ry, rz, tx, ty, tz) ended on a bound
    // How firmly the radiographs hold the pose (firmness.hpp): measured with firmness_evaluations
    // more evaluations after convergence when the budget leaves room (probed), else all 0.
    bool probed = false;
    double firmness[pose_parameters] = {0, 0, 0, 0, 0, 0};  // curvature along each parameter, per mm^2
    double weakest_firmness = 0.0;                           // smallest over all directions
    double weakest_direction[pose_parameters] = {0, 0, 0, 0, 0, 0};
    std::uint32_t weak = 0;  // bit k: parameter k takes part in a weakly constrained direction
};

// Status::ok unless the parameters themselves are bad (see Context::register_pose).
Status check_register_params(const RegisterParams &params);

}  // namespace drr
