#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs the Debian 12 packages the build, the tests and the tools need. Safe to run again.
# Usage: toolchain/setup.sh [--with-plastimatch] [--cross TRIPLE]...
#   --cross TRIPLE: Debian's cross g++ for TRIPLE (aarch64-linux-gnu, arm-linux-gnueabihf) and
#   qemu-user, which runs the cross-built tests
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config   # toolchain
  ccache                                         # toolchain/build.sh: objects compiled once across build folders
  clang libomp-14-dev                            # the second compiler the tests build with
  libeigen3-dev                                  # lib/: fixed-size geometry
  doctest-dev                                    # tests/
  libtiff-dev libpng-dev zlib1g-dev libcli11-dev # host_tools/
  nlohmann-json3-dev                             # host_tools/: scene files
  libdcmtk-dev                                   # host_tools/: DICOM CT series, radiographs, RT Images
  dcmtk dicom3tools                              # tests/: dcmodify bends a file, dciodvfy validates RT Images
  python3-dev pybind11-dev python3-numpy         # host_tools/python: the Python package drr
  python3-pytest python3-tifffile                # tests/python: pytest, drr-render's TIFFs read back
  python3-pydicom python3-matplotlib             # tests/python: a CT series another tool wrote; the example's figure
)
while (($# > 0)); do
  case "$1" in
    --with-plastimatch) packages+=(plastimatch) ;;            # the peer: drr-bench, drr-capture-range --radiographs, tests
    --cross) packages+=("g++-$2" qemu-user); shift ;;         # toolchain/cross.sh
    *) echo "setup: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi

sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
echo "setup: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
