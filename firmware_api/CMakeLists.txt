# SPDX-License-Identifier: Apache-2.0
# The C API the controller links: drr.h and a thin shim over the core, in one library that holds
# the core's objects too (static by default; DRR_BUILD_SHARED for a shared one that exports the
# drr_* functions alone).
option(DRR_BUILD_SHARED "Build libdrr as a shared library (default: static)" OFF)
if(DRR_BUILD_SHARED)
  add_library(drr SHARED src/drr_api.cpp $<TARGET_OBJECTS:drr_core>)
  # Only the C API leaves the library: the core's C++ symbols stay inside.
  target_link_options(drr PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/src/drr.map")
  set_target_properties(drr PROPERTIES SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
                                       VERSION ${PROJECT_VERSION})
else()
  add_library(drr STATIC src/drr_api.cpp $<TARGET_OBJECTS:drr_core>)
endif()
add_library(drr::drr ALIAS drr)
target_include_directories(drr PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The shim sees the core's headers (and Eigen's) as the core does; none of it is in drr.h, so
# nothing of it reaches the controller's build.
target_include_directories(drr PRIVATE $<TARGET_PROPERTY:drr_core,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(drr PRIVATE $<TARGET_PROPERTY:drr_core,INTERFACE_COMPILE_DEFINITIONS>)
target_compile_options(drr PRIVATE -fno-exceptions -fno-rtti $<TARGET_PROPERTY:drr_core,INTERFACE_COMPILE_OPTIONS>)
set_target_properties(drr PROPERTIES POSITION_INDEPENDENT_CODE ON)
# What a program linking the library needs besides it: the OpenMP runtime, and for the static
# library the C++ runtime and libm, so that a C controller links it with its C compiler. In the
# build tree, the OpenMP target; installed, the runtime found at configure time (drr_link_libraries
# below, also written into drr.pc).
set(drr_openmp_libraries ${OpenMP_CXX_LIBRARIES})
if(DRR_BUILD_SHARED)
  target_link_libraries(drr PRIVATE OpenMP::OpenMP_CXX)
  set(drr_link_libraries "")
else()
  set(drr_link_libraries ${drr_openmp_libraries} stdc++ m)
  target_link_libraries(drr INTERFACE $<BUILD_INTERFACE:OpenMP::OpenMP_CXX> $<INSTALL_INTERFACE:${drr_link_libraries}>)
endif()

include(package.cmake)

# The firmware's own programs (tools/: drr-timing, the target's timing program, and
# drr-context-sizes) and what they share with the host tools, which sit above this layer: the
# default phantom (phantom/) and the machine line (tools/machine.cpp). drr.h, the C++ standard
# library, OpenMP and POSIX only, so they build in the firmware and cross builds.
if(DRR_BUILD_TIMING OR DRR_BUILD_HOST_TOOLS)
  add_subdirectory(phantom)
  add_subdirectory(tools)
endif()
