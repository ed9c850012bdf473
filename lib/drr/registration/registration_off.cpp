// SPDX-License-Identifier: Apache-2.0
// A build without registration (DRR_WITH_REGISTRATION=OFF): drr_register() answers
// Status::unsupported, as it does for a context configured without DRR_FEATURE_REGISTRATION.
// None of the registration code is built (features.hpp).
#include "drr/common/context.hpp"

namespace drr {

Status Context::register_pose(const RegisterParams &, const Pose &, RegisterResult *) { return Status::unsupported; }

}  // namespace drr
