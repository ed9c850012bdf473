// SPDX-License-Identifier: Apache-2.0
#pragma once
// The OpenMP thread team of a context.

namespace drr {

// Starts the team once, so that later parallel regions of the same size reuse it and the
// OpenMP runtime allocates nothing after init. Must run on the thread that later renders.
// Returns the number of threads the runtime gave the team.
int warm_up_threads(int threads);

}  // namespace drr
