# Synthetic CT phantoms: the embedded default chest CT (torso) and analytic test volumes (box).
add_library(drr_phantom STATIC
  box.cpp
  chest_model.cpp
  skeleton.cpp
  torso.cpp
  vessel_tree.cpp)
# Users include "phantom/torso.hpp"; the headers include "io/volume.hpp" from the same root.
target_include_directories(drr_phantom PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_features(drr_phantom PUBLIC cxx_std_17)
target_link_libraries(drr_phantom PRIVATE OpenMP::OpenMP_CXX)
