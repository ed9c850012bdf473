# SPDX-License-Identifier: Apache-2.0
# The machine line of benchmark tables (standard library and uname): drr-timing's, and the host
# tools' benchmarks use it too.
add_library(drr_machine STATIC machine.cpp)
# Users include "tools/machine.hpp".
target_include_directories(drr_machine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_features(drr_machine PUBLIC cxx_std_17)
if(NOT DRR_BUILD_TIMING)
  return()
endif()

# drr-timing: drr.h, the default phantom (firmware_api/phantom, OpenMP only), the C++ standard
# library and POSIX. No host-only package, so it builds with DRR_BUILD_HOST_TOOLS=OFF and in the
# cross builds.
add_executable(drr-timing
  drr_timing.cpp
  timing_context.cpp
  timing_options.cpp
  timing_pin.cpp
  timing_registration.cpp
  timing_scene.cpp
  timing_slab.cpp
  timing_stats.cpp)
target_include_directories(drr-timing PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drr-timing PRIVATE drr::drr drr_machine drr_phantom OpenMP::OpenMP_CXX)
install(TARGETS drr-timing RUNTIME DESTINATION bin)

# drr-context-sizes: drr_context_size() of typical scenes (docs/building.md, "Leaving features out").
add_executable(drr-context-sizes context_sizes.cpp timing_context.cpp timing_options.cpp timing_scene.cpp)
target_include_directories(drr-context-sizes PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drr-context-sizes PRIVATE drr::drr drr_phantom)
install(TARGETS drr-context-sizes RUNTIME DESTINATION bin)
