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

# Features a scene may leave out: a build without one holds none of its code, and its calls return
# DRR_ERR_UNSUPPORTED (lib/core/features.hpp). README.md, "Leaving features out".
option(DRR_WITH_SIDDON "Exact ray casting (Siddon, Jacobs et al.); light slabs are built with it" ON)
option(DRR_WITH_TRILINEAR "Fixed-step trilinear ray casting" ON)
option(DRR_WITH_LIGHTFIELD "Light-field rendering from slabs, the slab calls and formats" ON)
option(DRR_WITH_REGISTRATION "drr_register(): similarity measures and optimisers" ON)
if(NOT DRR_WITH_SIDDON AND NOT DRR_WITH_TRILINEAR AND NOT DRR_WITH_LIGHTFIELD)
  message(FATAL_ERROR "DRR_WITH_SIDDON, DRR_WITH_TRILINEAR, DRR_WITH_LIGHTFIELD: at least one way to render is needed")
endif()
set(drr_all_features ON)
foreach(feature IN ITEMS SIDDON TRILINEAR LIGHTFIELD REGISTRATION)
  if(NOT DRR_WITH_${feature})
    set(drr_all_features OFF)
  endif()
endforeach()
# The host tools render with every method, build slabs and register: a trimmed build is a firmware build.
if(DRR_BUILD_HOST_TOOLS AND NOT drr_all_features)
  message(FATAL_ERROR "DRR_BUILD_HOST_TOOLS needs every DRR_WITH_* feature; set -DDRR_BUILD_HOST_TOOLS=OFF "
                      "for a feature-trimmed (firmware) build")
endif()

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
