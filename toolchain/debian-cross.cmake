# SPDX-License-Identifier: Apache-2.0
# What every Debian cross build here shares, included by toolchain/<triple>.cmake after it has
# set drr_cross_triple (the GNU triple of the cross g++) and drr_cross_qemu (the qemu-user
# program that runs the target's binaries).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_C_COMPILER ${drr_cross_triple}-gcc)
set(CMAKE_CXX_COMPILER ${drr_cross_triple}-g++)
# Target libraries from the cross sysroot; Eigen and doctest are header-only, taken from the host.
set(CMAKE_FIND_ROOT_PATH /usr/${drr_cross_triple})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
# ctest, and doctest's test discovery at build time, run the target's binaries through qemu.
set(CMAKE_CROSSCOMPILING_EMULATOR ${drr_cross_qemu} -L /usr/${drr_cross_triple})
