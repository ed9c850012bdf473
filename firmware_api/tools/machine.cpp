// SPDX-License-Identifier: Apache-2.0
#include "tools/machine.hpp"

#include <fstream>
#include <thread>

#include <sys/utsname.h>

namespace drr::bench {

std::string describe_machine() {
    std::string cpu = "unknown CPU";
    std::ifstream cpuinfo("/proc/cpuinfo");
    for (std::string line; std::getline(cpuinfo, line);)
        if (line.rfind("model name", 0) == 0) {
            cpu = line.substr(line.find(':') + 2);
            break;
        }
    std::string text = cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " hardware threads";
    utsname name{};
    if (uname(&name) == 0) text += std::string(", ") + name.sysname + " " + name.release + " " + name.machine;
    return text;
}

}  // namespace drr::bench
