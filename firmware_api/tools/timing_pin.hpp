// SPDX-License-Identifier: Apache-2.0
#pragma once
// Thread pinning for drr-timing: OpenMP thread i on the i-th CPU this process may run on.
#include <string>

namespace drr::timing {

// The CPUs this process may run on (its affinity mask), at least 1.
int usable_cpus();

// In a parallel region of `threads` threads (the team the library's context runs on: OpenMP
// reuses the same threads for the same count from the same thread), pins thread i to the
// (i mod n)-th of the n usable CPUs with sched_setaffinity, then checks in a second region that
// every thread still runs on its CPU alone. Returns "" on success, else what failed.
std::string pin_threads(int threads);

}  // namespace drr::timing
