// SPDX-License-Identifier: Apache-2.0
#pragma once
// How every host tool's main() ends: parse the command line (CLI11's own errors, --help
// included, keep its messages and exit statuses), run, and report an exception as
// "TOOL: what went wrong" on stderr with exit status 1.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

namespace drr::tools {

template <typename Run>
int parse_and_run(CLI::App &app, int argc, char **argv, const char *tool, Run run) {
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError &e) {
        return app.exit(e);
    }
    try {
        return run();
    } catch (const std::exception &e) {
        std::fprintf(stderr, "%s: %s\n", tool, e.what());
        return 1;
    }
}

}  // namespace drr::tools
