# SPDX-License-Identifier: Apache-2.0
# Checks that libdrr holds the code of exactly the features it was built with (ctest
# feature_symbols). The feature-to-file map is the tree's (lib/features.cmake): each feature
# folder's feature.cmake lists its source files, each with a marker, a function that only that
# file defines. A marker is in the library's symbol table (nm -C) exactly when DRR_WITH_<FEATURE>
# is on, and in a static library so is the file's object. A feature file listed without a marker
# fails at configure time, so a new file cannot slip in unchecked; a renamed function fails the
# full build's run.
# Usage: cmake -DNM=nm -DLIBRARY=libdrr.a -DWITH_SIDDON=ON|OFF ... -P feature_symbols.cmake
cmake_policy(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/../lib/features.cmake)

# Every source file of a folder is in the map: one left out of feature.cmake would be built by no
# option (or, in drr/common, by every build without being listed there).
set(failures 0)
set(listed ${DRR_COMMON_SOURCES})
foreach(feature IN LISTS DRR_FEATURES)
  list(APPEND listed ${DRR_FEATURE_SOURCES_${feature}} ${DRR_FEATURE_OFF_${feature}})
endforeach()
file(GLOB_RECURSE in_tree RELATIVE ${drr_features_dir} ${drr_features_dir}/drr/*.cpp)
foreach(source IN LISTS in_tree)
  if(NOT source IN_LIST listed)
    message(SEND_ERROR "lib/${source} is in no folder's sources (lib/features.cmake)")
    math(EXPR failures "${failures} + 1")
  endif()
endforeach()

execute_process(COMMAND ${NM} -C --defined-only ${LIBRARY} OUTPUT_VARIABLE symbols RESULT_VARIABLE nm_status
                ERROR_VARIABLE nm_errors)
if(NOT nm_status EQUAL 0)
  message(FATAL_ERROR "${NM} ${LIBRARY} failed: ${nm_errors}")
endif()
set(archive OFF)
if(LIBRARY MATCHES "\\.a$")
  set(archive ON)  # nm names each object of an archive: "file.cpp.o:"
endif()

foreach(feature IN LISTS DRR_FEATURES)
  set(failures_before ${failures})
  set(sources ${DRR_FEATURE_SOURCES_${feature}})
  list(LENGTH sources count)
  math(EXPR last "${count} - 1")
  foreach(index RANGE 0 ${last})
    list(GET sources ${index} source)
    list(GET DRR_FEATURE_MARKERS_${feature} ${index} marker)
    get_filename_component(file "${source}" NAME)
    string(FIND "${symbols}" "${marker}" at)
    set(found ON)
    if(at EQUAL -1)
      set(found OFF)
    endif()
    set(object_found ${found})
    if(archive)
      string(REPLACE "." "\\." file_pattern "${file}")
      string(REGEX MATCH "(^|\n)${file_pattern}\\.o:\n" object "${symbols}")
      if(object)
        set(object_found ON)
      else()
        set(object_found OFF)
      endif()
    endif()
    if(WITH_${feature} AND NOT (found AND object_found))
      message(SEND_ERROR "${feature} is built in, but ${file} (${marker}...) is not in ${LIBRARY}")
      math(EXPR failures "${failures} + 1")
    elseif(NOT WITH_${feature} AND (found OR object_found))
      message(SEND_ERROR "${feature} is left out, but ${file} (${marker}...) is in ${LIBRARY}")
      math(EXPR failures "${failures} + 1")
    endif()
  endforeach()
  if(NOT failures EQUAL failures_before)
    message(STATUS "${feature}: wrong (see above)")
  elseif(WITH_${feature})
    message(STATUS "${feature}: in (${count} files, each found)")
  else()
    message(STATUS "${feature}: left out (none of its ${count} files found)")
  endif()
endforeach()
if(failures GREATER 0)
  message(FATAL_ERROR "${failures} check(s) failed")
endif()
