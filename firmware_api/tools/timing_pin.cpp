// SPDX-License-Identifier: Apache-2.0
#include "timing_pin.hpp"

#include <sched.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include <omp.h>

namespace drr::timing {
namespace {

// The usable CPUs' numbers, in increasing order.
std::vector<int> cpu_list() {
    std::vector<int> cpus;
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0)
        for (int c = 0; c < CPU_SETSIZE; ++c)
            if (CPU_ISSET(c, &set)) cpus.push_back(c);
    if (cpus.empty()) cpus.push_back(0);
    return cpus;
}

}  // namespace

int usable_cpus() { return int(cpu_list().size()); }

std::string pin_threads(int threads) {
    const std::vector<int> cpus = cpu_list();
    std::vector<int> error(std::size_t(threads), 0), placed(std::size_t(threads), 0);
    int team = 0;
#pragma omp parallel num_threads(threads)
    {
        const int i = omp_get_thread_num();
        if (i == 0) team = omp_get_num_threads();
        cpu_set_t set;
        CPU_ZERO(&set);
        CPU_SET(cpus[std::size_t(i) % cpus.size()], &set);
        error[std::size_t(i)] = sched_setaffinity(0, sizeof set, &set) == 0 ? 0 : errno;
    }
    if (team != threads)
        return "the OpenMP team has " + std::to_string(team) + " threads, not " + std::to_string(threads);
    for (int i = 0; i < threads; ++i)
        if (error[std::size_t(i)] != 0)
            return "sched_setaffinity of thread " + std::to_string(i) + ": " + std::strerror(error[std::size_t(i)]);
#pragma omp parallel num_threads(threads)
    {
        const int i = omp_get_thread_num();
        cpu_set_t set;
        CPU_ZERO(&set);
        const int cpu = cpus[std::size_t(i) % cpus.size()];
        placed[std::size_t(i)] =
            sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) == 1 && CPU_ISSET(cpu, &set);
    }
    for (int i = 0; i < threads; ++i)
        if (!placed[std::size_t(i)])
            return "thread " + std::to_string(i) + " is not on its CPU in the next parallel region";
    return "";
}

}  // namespace drr::timing
