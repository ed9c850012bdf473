#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Cross-builds the firmware (lib/, firmware_api/ and their tests; no host tools, so no libtiff or
# other host-only package) for TRIPLE with toolchain/TRIPLE.cmake, and runs its tests under
# qemu-user (the toolchain file names it as CMake's cross-compiling emulator, so ctest and
# doctest's test discovery at build time go through it). Installs the cross g++ and qemu-user.
# Figures under qemu check function, not speed. As many tests run at a time as there are cores:
# most of them run one thread, and emulated they take minutes where natively they take seconds.
# Usage: toolchain/cross.sh TRIPLE [BUILD_DIR]   (TRIPLE: aarch64-linux-gnu, arm-linux-gnueabihf)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
triple=${1:?usage: toolchain/cross.sh TRIPLE [BUILD_DIR]}
build=${2:-$root/build-$triple}
[[ -f "$root/toolchain/$triple.cmake" ]] || { echo "cross: no toolchain/$triple.cmake" >&2; exit 2; }
"$root/toolchain/setup.sh" --cross "$triple"
"$root/toolchain/build.sh" "$build" -DCMAKE_TOOLCHAIN_FILE="$root/toolchain/$triple.cmake" -DDRR_BUILD_HOST_TOOLS=OFF
ctest --test-dir "$build" --output-on-failure --timeout 1800 -j "$(nproc)"
