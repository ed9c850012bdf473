#!/usr/bin/env bash
# Installs what the tests need, builds with g++ and with clang (warnings are errors) and runs
# the whole test suite with both, then once more under ASan + UBSan (clang; toolchain/sanitize.sh).
# Usage: toolchain/test.sh
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/toolchain/setup.sh"

echo "== g++: build and test"
CC=gcc CXX=g++ "$root/toolchain/build.sh" "$root/build-gcc"
ctest --test-dir "$root/build-gcc" --output-on-failure --timeout 600

echo "== clang: build and test"
CC=clang CXX=clang++ "$root/toolchain/build.sh" "$root/build-clang"
ctest --test-dir "$root/build-clang" --output-on-failure --timeout 600

echo "== clang, AddressSanitizer + UndefinedBehaviorSanitizer: build and test"
"$root/toolchain/sanitize.sh" "$root/build-asan"
