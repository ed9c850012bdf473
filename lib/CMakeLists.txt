# The core: no I/O, no allocation after init, no exceptions (built without them, so none can
# leave it). Depends on Eigen and OpenMP alone. An object library: its objects go into the one
# archive the controller links (libdrr.a, firmware_api/), and the core's own tests link them too.
add_library(drr_core OBJECT
  core/binning.cpp
  core/checksum.cpp
  core/context.cpp
  core/context_register.cpp
  core/context_slab.cpp
  core/geometry.cpp
  core/lightfield.cpp
  core/lightfield_avx2.cpp
  core/planner.cpp
  core/render.cpp
  core/siddon.cpp
  core/similarity.cpp
  core/siddon_packet.cpp
  core/slab_geometry.cpp
  core/slab_header.cpp
  core/slab_values.cpp
  core/threads.cpp
  core/trilinear.cpp
  core/trilinear_avx2.cpp
  core/trilinear_packet.cpp
  core/volume.cpp)
target_include_directories(drr_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drr_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
target_compile_options(drr_core PRIVATE -fno-exceptions -fno-rtti)
# Eigen must not allocate behind our back: fixed-size types only, enforced.
target_compile_definitions(drr_core PUBLIC EIGEN_NO_MALLOC EIGEN_NO_DEBUG)
set_target_properties(drr_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
