#!/usr/bin/env bash
# Installs what the tests need, builds with g++ and with clang (warnings are errors) and runs
# the whole test suite with both, then builds the library with every combination of features and
# tests six feature-trimmed firmware builds (toolchain/features.sh), then the whole suite once more
# under ASan + UBSan (clang; toolchain/sanitize.sh),
# then cross-builds the firmware for 64-bit and 32-bit Arm and runs its tests under qemu-user
# (toolchain/cross.sh), and last installs the package and builds the example controller against
# it (toolchain/package.sh).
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

echo "== feature-trimmed builds (g++): library sizes, and the tests of six trimmed firmware builds"
"$root/toolchain/features.sh" "$root/build-features"

echo "== clang, AddressSanitizer + UndefinedBehaviorSanitizer: build and test"
"$root/toolchain/sanitize.sh" "$root/build-asan"

echo "== aarch64 (Debian's cross g++): firmware build, tests under qemu-aarch64"
"$root/toolchain/cross.sh" aarch64-linux-gnu "$root/build-aarch64"

echo "== 32-bit Arm, hard float (Debian's cross g++): firmware build, tests under qemu-arm"
"$root/toolchain/cross.sh" arm-linux-gnueabihf "$root/build-armhf"

echo "== the installed package: the example controller through find_package(drr) and pkg-config"
"$root/toolchain/package.sh" "$root/build-package"
