# SPDX-License-Identifier: Apache-2.0
# Synthetic CT phantoms in host memory: the embedded default chest CT (torso), analytic test
# volumes (box), the validation set of CTs unlike the chest (blocks, fine_detail, metal, with
# ct_noise), and the owned volume they fill (ct_volume.hpp). Standard C++ and OpenMP only, so
# that drr-timing builds it for the target; the host tools and the tests use it too (they sit
# above the firmware layer).
add_library(drr_phantom STATIC
  blocks.cpp
  box.cpp
  chest_model.cpp
  ct_noise.cpp
  fine_detail.cpp
  inserts.cpp
  metal.cpp
  skeleton.cpp
  torso.cpp
  vessel_tree.cpp)
target_link_libraries(drr_phantom PUBLIC drr_ct_volume PRIVATE OpenMP::OpenMP_CXX)

# The owned CT volume alone (header only), for the host tools' readers, which return one.
# Users include "phantom/ct_volume.hpp" (and "phantom/torso.hpp" through drr_phantom).
add_library(drr_ct_volume INTERFACE)
target_include_directories(drr_ct_volume INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_features(drr_ct_volume INTERFACE cxx_std_17)
