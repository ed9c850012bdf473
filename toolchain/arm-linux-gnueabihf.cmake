# Cross build for 32-bit Arm Linux (ARMv7, hard float) with Debian's cross g++
# (g++-arm-linux-gnueabihf, with its libgomp) and qemu-user, which runs the tests (ctest) and
# doctest's test discovery at build time. Also the 32-bit check: size_t and pointers of 4 bytes.
# Usage: cmake -S . -B build-armhf -DCMAKE_TOOLCHAIN_FILE=toolchain/arm-linux-gnueabihf.cmake
#        -DDRR_BUILD_HOST_TOOLS=OFF   (or toolchain/cross.sh arm-linux-gnueabihf)
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-linux-gnueabihf-gcc)
set(CMAKE_CXX_COMPILER arm-linux-gnueabihf-g++)
# g++ notes that GCC 7.1 changed how some std iterators are passed on this ABI: a note about
# mixing old objects, which this build does not do, not a defect.
set(CMAKE_CXX_FLAGS_INIT -Wno-psabi)
# Target libraries from the cross sysroot; Eigen and doctest are header-only, taken from the host.
set(CMAKE_FIND_ROOT_PATH /usr/arm-linux-gnueabihf)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm -L /usr/arm-linux-gnueabihf)
