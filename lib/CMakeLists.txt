# The core: no I/O, no allocation after init, no exceptions (built without them, so none can
# leave it). Depends on Eigen and OpenMP alone. An object library: its objects go into the one
# archive the controller links (libdrr.a, firmware_api/), and the core's own tests link them too.
#
# Each feature's files are built only with its DRR_WITH_* option (root CMakeLists.txt); without it,
# <feature>_off.cpp answers the C API's calls of it with DRR_ERR_UNSUPPORTED (core/features.hpp).
set(drr_core_sources
  core/calibration.cpp
  core/context.cpp
  core/geometry.cpp
  core/planner.cpp
  core/render.cpp
  core/threads.cpp
  core/view_output.cpp
  core/volume.cpp)
set(drr_feature_sources_SIDDON core/siddon.cpp core/siddon_image.cpp core/siddon_packet.cpp)
set(drr_feature_sources_TRILINEAR core/trilinear.cpp core/trilinear_avx2.cpp core/trilinear_packet.cpp)
set(drr_feature_sources_LIGHTFIELD core/checksum.cpp core/context_slab.cpp core/ct_fingerprint.cpp core/lightfield.cpp
  core/lightfield_avx2.cpp core/slab_geometry.cpp core/slab_header.cpp core/slab_values.cpp)
set(drr_feature_sources_REGISTRATION core/binning.cpp core/context_register.cpp core/similarity.cpp)
set(drr_feature_off_LIGHTFIELD core/lightfield_off.cpp)
set(drr_feature_off_REGISTRATION core/registration_off.cpp)
foreach(feature IN ITEMS SIDDON TRILINEAR LIGHTFIELD REGISTRATION)
  if(DRR_WITH_${feature})
    list(APPEND drr_core_sources ${drr_feature_sources_${feature}})
  else()
    list(APPEND drr_core_sources ${drr_feature_off_${feature}})
  endif()
endforeach()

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
# Each feature's files, for the test that checks what the library holds (tests/feature_symbols.cmake).
foreach(feature IN ITEMS SIDDON TRILINEAR LIGHTFIELD REGISTRATION)
  set_property(TARGET drr_core PROPERTY DRR_FEATURE_SOURCES_${feature} ${drr_feature_sources_${feature}})
endforeach()
