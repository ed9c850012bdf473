# SPDX-License-Identifier: Apache-2.0
# The features a build may leave out, read from the tree: each is a folder of lib/drr/ whose
# feature.cmake names its sources, switched by the CMake option DRR_WITH_<NAME>. This file is the
# one list of them; the root CMakeLists.txt (options), lib/CMakeLists.txt (what is built),
# tests/ (what is tested, and tests/feature_symbols.cmake, what the library must hold) and
# toolchain/features.sh (the combinations) all take it from here. Included from CMake projects
# and from `cmake -P` scripts alike; `cmake -P lib/features.cmake` prints the names.
#
# After including it:
#   DRR_FEATURES                  the names, in the order of their DRR_FEATURE_* bits in drr.h
#   DRR_FEATURE_BIT_<NAME>        that bit's value (1, 2, 4, ...)
#   DRR_FEATURE_SUMMARY_<NAME>    one line for the option's help
#   DRR_FEATURE_RENDERS_<NAME>    ON for a way to render (a build needs at least one)
#   DRR_FEATURE_SOURCES_<NAME>    its source files (paths below lib/), built with the option on
#   DRR_FEATURE_MARKERS_<NAME>    for each of those, a function that file alone defines
#   DRR_FEATURE_OFF_<NAME>        the files built instead with the option off
#   DRR_COMMON_SOURCES            what every build holds (lib/drr/common)
set(drr_features_dir ${CMAKE_CURRENT_LIST_DIR})

# drr_feature(NAME SUMMARY [RENDERS] SOURCES file marker [file marker ...] [OFF file ...]),
# called by each folder's feature.cmake.
macro(drr_feature name summary)
  cmake_parse_arguments(drr_feature_arg "RENDERS" "" "SOURCES;OFF" ${ARGN})
  list(LENGTH DRR_FEATURES drr_feature_index)
  math(EXPR DRR_FEATURE_BIT_${name} "1 << ${drr_feature_index}")
  list(APPEND DRR_FEATURES ${name})
  set(DRR_FEATURE_SUMMARY_${name} "${summary}")
  set(DRR_FEATURE_RENDERS_${name} ${drr_feature_arg_RENDERS})
  set(DRR_FEATURE_SOURCES_${name} "")
  set(DRR_FEATURE_MARKERS_${name} "")
  set(DRR_FEATURE_OFF_${name} "")
  string(TOLOWER ${name} drr_feature_folder)
  list(LENGTH drr_feature_arg_SOURCES drr_feature_count)
  math(EXPR drr_feature_odd "${drr_feature_count} % 2")
  if(drr_feature_count EQUAL 0 OR drr_feature_odd)
    message(FATAL_ERROR "lib/drr/${drr_feature_folder}/feature.cmake: SOURCES takes pairs of a file and its marker")
  endif()
  math(EXPR drr_feature_last "${drr_feature_count} - 1")
  foreach(drr_feature_at RANGE 0 ${drr_feature_last} 2)
    math(EXPR drr_feature_next "${drr_feature_at} + 1")
    list(GET drr_feature_arg_SOURCES ${drr_feature_at} drr_feature_file)
    list(GET drr_feature_arg_SOURCES ${drr_feature_next} drr_feature_marker)
    list(APPEND DRR_FEATURE_SOURCES_${name} drr/${drr_feature_folder}/${drr_feature_file})
    list(APPEND DRR_FEATURE_MARKERS_${name} "${drr_feature_marker}")
  endforeach()
  foreach(drr_feature_file IN LISTS drr_feature_arg_OFF)
    list(APPEND DRR_FEATURE_OFF_${name} drr/${drr_feature_folder}/${drr_feature_file})
  endforeach()
endmacro()

set(DRR_FEATURES "")
include(${drr_features_dir}/drr/common/sources.cmake)
# In the order of drr.h's DRR_FEATURE_* bits (tests/test_features.cpp checks that they agree).
foreach(drr_feature_folder IN ITEMS siddon trilinear lightfield registration)
  include(${drr_features_dir}/drr/${drr_feature_folder}/feature.cmake)
endforeach()

get_filename_component(drr_features_script "${CMAKE_SCRIPT_MODE_FILE}" ABSOLUTE)
if(drr_features_script STREQUAL CMAKE_CURRENT_LIST_FILE)
  foreach(name IN LISTS DRR_FEATURES)  # on standard output, a line each: NAME [renders]
    set(drr_features_line ${name})
    if(DRR_FEATURE_RENDERS_${name})
      set(drr_features_line "${name} renders")
    endif()
    execute_process(COMMAND ${CMAKE_COMMAND} -E echo "${drr_features_line}")
  endforeach()
endif()
