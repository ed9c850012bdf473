cmake_minimum_required(VERSION 3.25)

# The version lives in one place, firmware_api/include/drr/drr.h; the project reads it from there.
file(STRINGS firmware_api/include/drr/drr.h drr_version_lines REGEX "^#define DRR_VERSION_(MAJOR|MINOR|PATCH) ")
foreach(line IN LISTS drr_version_lines)
  string(REGEX MATCH "DRR_VERSION_([A-Z]+) ([0-9]+)" _ "${line}")
  set(drr_version_${CMAKE_MATCH_1} ${CMAKE_MATCH_2})
endforeach()

project(drr VERSION ${drr_version_MAJOR}.${drr_version_MINOR}.${drr_version_PATCH} LANGUAGES C CXX)

option(DRR_BUILD_HOST_TOOLS "Build the host tools (need libtiff, libpng, zlib, CLI11)" ON)
option(DRR_BUILD_TESTS "Build the test suite" ON)
option(DRR_BUILD_TIMING "Build drr-timing, the target's timing program (firmware dependencies only)" ON)

include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

add_compile_options(-Wall -Wextra -Wpedantic)

# Sanitizer builds (toolchain/sanitize.sh): everything with these -fsanitize= checks, any report
# fatal. test_alloc, which counts heap calls through a malloc of its own, is left out of them.
set(DRR_SANITIZE "" CACHE STRING "-fsanitize= checks for the whole build, e.g. address,undefined (empty: none)")
if(DRR_SANITIZE)
  add_compile_options(-fsanitize=${DRR_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${DRR_SANITIZE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_subdirectory(lib)
add_subdirectory(firmware_api)
# The default phantom: the host tools and drr-timing build it; it needs only OpenMP.
if(DRR_BUILD_HOST_TOOLS OR DRR_BUILD_TIMING)
  add_subdirectory(host_tools/phantom)
endif()
if(DRR_BUILD_HOST_TOOLS)
  add_subdirectory(host_tools)
endif()
if(DRR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
