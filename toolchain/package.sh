#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The installable package, checked as a controller's build would use it: installs the firmware
# build (cmake --install: libdrr, drr.h, the CMake package and drr.pc) into a staging prefix, as
# a static and as a shared library, and builds and runs the example controller
# (firmware_api/examples/controller.c) against each, through find_package(drr) and through
# pkg-config. The example checks that drr.h, the library and the package agree on the versions.
# Then the Python package as a physicist installs it (cmake --install --component python, into a
# staging prefix here instead of /usr/local), imported from there by Debian's python3 outside the
# tree, running docs/examples/drr_in_python.py.
# Usage: toolchain/package.sh [WORK_DIR]   (default build-package)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
work=${1:-$root/build-package}
"$root/toolchain/setup.sh"
for kind in static shared; do
  shared=OFF
  if [[ $kind == shared ]]; then shared=ON; fi
  prefix=$work/$kind/prefix
  "$root/toolchain/build.sh" "$work/$kind/build" -DDRR_BUILD_HOST_TOOLS=OFF -DDRR_BUILD_TESTS=OFF \
    -DDRR_BUILD_SHARED=$shared -DCMAKE_INSTALL_PREFIX="$prefix"
  rm -rf "$prefix"
  cmake --install "$work/$kind/build" >/dev/null

  echo "== $kind library, find_package(drr)"
  cmake -S "$root/firmware_api/examples" -B "$work/$kind/example" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_COMPILE_WARNING_AS_ERROR=ON >/dev/null
  cmake --build "$work/$kind/example" >/dev/null
  "$work/$kind/example/controller"

  echo "== $kind library, pkg-config"
  export PKG_CONFIG_PATH
  PKG_CONFIG_PATH=$(dirname "$(find "$prefix" -name drr.pc)")
  cc -std=c99 -O2 -Wall -Wextra -Werror $(pkg-config --cflags drr) \
    -DDRR_PACKAGE_VERSION="\"$(pkg-config --modversion drr)\"" \
    -DDRR_PACKAGE_SLAB_FORMAT_VERSION="$(pkg-config --variable=slab_format_version drr)" \
    -DDRR_PACKAGE_FEATURES="\"$(pkg-config --variable=features drr)\"" \
    -o "$work/$kind/controller-pkg-config" "$root/firmware_api/examples/controller.c" \
    $(pkg-config --libs drr) -Wl,-rpath,"$(pkg-config --variable=libdir drr)" -lm
  "$work/$kind/controller-pkg-config"
done

echo "== the Python package, cmake --install --component python"
prefix=$work/python/prefix
DRR_BUILD_TARGET=drr_python "$root/toolchain/build.sh" "$work/python/build" -DDRR_BUILD_TESTS=OFF \
  -DCMAKE_INSTALL_PREFIX="$prefix"
rm -rf "$prefix"
cmake --install "$work/python/build" --component python >/dev/null
site=$(find "$prefix" -type d -name dist-packages)
(cd "$work" && PYTHONPATH=$site /usr/bin/python3 -c \
  'import drr, sys; assert drr.__file__.startswith(sys.argv[1]), drr.__file__; print("drr", drr.__version__, "from", drr.__file__)' "$site")
(cd "$work" && PYTHONPATH=$site /usr/bin/python3 "$root/docs/examples/drr_in_python.py" --size 96 --figure "$work/python/example.png")
