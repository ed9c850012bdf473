#include "threads.hpp"

namespace drr {

void warm_up_threads(int threads) {
    if (threads <= 1) return;
    // Two regions: the first creates the team, the second shows the runtime its cached team.
    for (int round = 0; round < 2; ++round) {
#pragma omp parallel num_threads(threads)
        {
        }
    }
}

}  // namespace drr
