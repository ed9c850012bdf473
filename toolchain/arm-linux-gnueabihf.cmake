# SPDX-License-Identifier: Apache-2.0
# Cross build for 32-bit Arm Linux (ARMv7, hard float) with Debian's cross g++
# (g++-arm-linux-gnueabihf, with its libgomp) and qemu-user, which runs the tests (ctest) and
# doctest's test discovery at build time. Also the 32-bit check: size_t and pointers of 4 bytes.
# Usage: cmake -S . -B build-armhf -DCMAKE_TOOLCHAIN_FILE=toolchain/arm-linux-gnueabihf.cmake
#        -DDRR_BUILD_HOST_TOOLS=OFF   (or toolchain/cross.sh arm-linux-gnueabihf)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(drr_cross_triple arm-linux-gnueabihf)
set(drr_cross_qemu qemu-arm)
# g++ notes that GCC 7.1 changed how some std iterators are passed on this ABI: a note about
# mixing old objects, which this build does not do, not a defect.
set(CMAKE_CXX_FLAGS_INIT -Wno-psabi)
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
