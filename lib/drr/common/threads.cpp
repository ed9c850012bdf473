// SPDX-License-Identifier: Apache-2.0
#include "drr/common/threads.hpp"

#include <omp.h>

namespace drr {

int warm_up_threads(int threads) {
    if (threads <= 1) return 1;
    // The body must do something, else the compiler drops the region and the team is first
    // started (and allocated) by the first render. Two rounds: the first creates the team and
    // the runtime's thread pool, the second runs on what the first left cached.
    int team = 0;
    for (int round = 0; round < 2; ++round) {
#pragma omp parallel num_threads(threads)
        {
            if (omp_get_thread_num() == 0) team = omp_get_num_threads();
        }
    }
    return team;
}

}  // namespace drr
