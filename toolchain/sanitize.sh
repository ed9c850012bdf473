#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (clang, every report
# fatal), the fuzz corpora's replay included; test_alloc is left out (it replaces malloc, as ASan
# does). Usage: toolchain/sanitize.sh [BUILD_DIR]   (default build-asan)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$root/build-asan}
"$root/toolchain/setup.sh"
CC=clang CXX=clang++ "$root/toolchain/build.sh" "$build" -DDRR_SANITIZE=address,undefined
# Leaks count too, but for the OpenMP runtime's thread-pool state (toolchain/lsan.supp).
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 LSAN_OPTIONS=suppressions=$root/toolchain/lsan.supp \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir "$build" --output-on-failure --timeout 1800 -j2
