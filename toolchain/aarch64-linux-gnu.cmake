# SPDX-License-Identifier: Apache-2.0
# Cross build for 64-bit Arm Linux with Debian's cross g++ (g++-aarch64-linux-gnu, with its
# libgomp) and qemu-user, which runs the tests (ctest) and doctest's test discovery at build time.
# Usage: cmake -S . -B build-aarch64 -DCMAKE_TOOLCHAIN_FILE=toolchain/aarch64-linux-gnu.cmake
#        -DDRR_BUILD_HOST_TOOLS=OFF   (or toolchain/cross.sh aarch64-linux-gnu)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(drr_cross_triple aarch64-linux-gnu)
set(drr_cross_qemu qemu-aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
