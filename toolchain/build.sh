#!/usr/bin/env bash
# Configures and builds one build folder. Usage: toolchain/build.sh BUILD_DIR [cmake options...]
# Warnings are errors here: g++ 12 and clang 14 must both build without any.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$1
shift
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_COMPILE_WARNING_AS_ERROR=ON "$@" >/dev/null
cmake --build "$build" --parallel "$(nproc)"
