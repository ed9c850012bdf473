// SPDX-License-Identifier: Apache-2.0
#pragma once
// What machine a benchmark ran on, for the tables it prints.
#include <string>

namespace drr::bench {

// "Intel(R) Xeon(R) Processor, 2 cores, Linux 6.1" or as much of it as can be read.
std::string describe_machine();

}  // namespace drr::bench
