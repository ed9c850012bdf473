# The core: no I/O, no allocation after init, no exceptions (built without them, so none can
# leave it). Depends on Eigen and OpenMP alone. An object library: its objects go into the one
# archive the controller links (libdrr.a, firmware_api/), and the core's own tests link them too.
#
# Each feature's files are built only with its DRR_WITH_* option (root CMakeLists.txt); without it,
# <feature>_off.cpp answers the C API's calls of it with DRR_ERR_UNSUPPORTED (core/features.hpp).
set(drr_core_sources
  core/context.cpp
  core/geometry.cpp
  core/planner.cpp
  core/render.cpp
  core/threads.cpp
  core/volume.cpp)
if(DRR_WITH_SIDDON)
  list(APPEND drr_core_sources core/siddon.cpp core/siddon_image.cpp core/siddon_packet.cpp)
endif()
if(DRR_WITH_TRILINEAR)
  list(APPEND drr_core_sources core/trilinear.cpp core/trilinear_avx2.cpp core/trilinear_packet.cpp)
endif()
if(DRR_WITH_LIGHTFIELD)
  list(APPEND drr_core_sources core/checksum.cpp core/context_slab.cpp core/ct_fingerprint.cpp core/lightfield.cpp
    core/lightfield_avx2.cpp core/slab_geometry.cpp core/slab_header.cpp core/slab_values.cpp)
else()
  list(APPEND drr_core_sources core/lightfield_off.cpp)
endif()
if(DRR_WITH_REGISTRATION)
  list(APPEND drr_core_sources core/binning.cpp core/context_register.cpp core/similarity.cpp)
else()
  list(APPEND drr_core_sources core/registration_off.cpp)
endif()

add_library(drr_core OBJECT ${drr_core_sources})
target_include_directories(drr_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drr_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
target_compile_options(drr_core PRIVATE -fno-exceptions -fno-rtti)
# Eigen must not allocate behind our back: fixed-size types only, enforced.
target_compile_definitions(drr_core PUBLIC EIGEN_NO_MALLOC EIGEN_NO_DEBUG)
# What this build holds, as 0/1 for core/features.hpp (and the core's tests).
foreach(feature IN ITEMS SIDDON TRILINEAR LIGHTFIELD REGISTRATION)
  if(DRR_WITH_${feature})
    target_compile_definitions(drr_core PUBLIC DRR_WITH_${feature}=1)
  else()
    target_compile_definitions(drr_core PUBLIC DRR_WITH_${feature}=0)
  endif()
endforeach()
set_target_properties(drr_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
