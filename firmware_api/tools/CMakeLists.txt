# drr-timing: drr.h, the default phantom (host_tools/phantom, OpenMP only), the C++ standard
# library and POSIX. No host-only package, so it builds with DRR_BUILD_HOST_TOOLS=OFF and in the
# cross builds. The machine line is host_tools/bench/machine.cpp (standard library and uname).
add_executable(drr-timing
  drr_timing.cpp
  timing_context.cpp
  timing_options.cpp
  timing_pin.cpp
  timing_registration.cpp
  timing_scene.cpp
  timing_slab.cpp
  timing_stats.cpp
  ${PROJECT_SOURCE_DIR}/host_tools/bench/machine.cpp)
target_include_directories(drr-timing PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/host_tools)
target_link_libraries(drr-timing PRIVATE drr::drr drr_phantom OpenMP::OpenMP_CXX)
install(TARGETS drr-timing RUNTIME DESTINATION bin)

# drr-context-sizes: drr_context_size() of typical scenes (README.md, "Leaving features out").
add_executable(drr-context-sizes context_sizes.cpp timing_context.cpp timing_options.cpp timing_scene.cpp)
target_include_directories(drr-context-sizes PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/host_tools)
target_link_libraries(drr-context-sizes PRIVATE drr::drr drr_phantom)
install(TARGETS drr-context-sizes RUNTIME DESTINATION bin)
