# SPDX-License-Identifier: Apache-2.0
# cmake --install: the library, drr.h, a CMake package (find_package(drr) gives drr::drr) and a
# pkg-config file (drr.pc). Every version here is the project's, read from drr.h (the one source
# of truth, see the top-level CMakeLists.txt); drr.pc also names the slab format version.
include(CMakePackageConfigHelpers)
file(STRINGS include/drr/drr.h drr_slab_version_line REGEX "^#define DRR_SLAB_FORMAT_VERSION ")
string(REGEX MATCH "[0-9]+" DRR_SLAB_FORMAT_VERSION "${drr_slab_version_line}")
# The features this build holds (DRR_WITH_*), as the package states them: lower-case names.
set(DRR_PACKAGE_FEATURES "")
foreach(feature IN LISTS DRR_FEATURES)
  if(DRR_WITH_${feature})
    string(TOLOWER ${feature} name)
    list(APPEND DRR_PACKAGE_FEATURES ${name})
  endif()
endforeach()
string(REPLACE ";" " " DRR_PACKAGE_FEATURES_PC "${DRR_PACKAGE_FEATURES}")

install(TARGETS drr EXPORT drrTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/drr/drr.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/drr)
# Apache-2.0 asks whoever passes the library on to pass its licence on too.
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})

set(drr_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/drr)
install(EXPORT drrTargets NAMESPACE drr:: DESTINATION ${drr_cmake_dir})
configure_package_config_file(drrConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/drrConfig.cmake
  INSTALL_DESTINATION ${drr_cmake_dir})
# Before 1.0 a minor version may change the API: only the same major.minor is compatible.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/drrConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/drrConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/drrConfigVersion.cmake
  DESTINATION ${drr_cmake_dir})

# pkg-config: the runtime libraries as -L/-l flags (the static library needs them at link time,
# the shared one carries them itself).
set(drr_pc_libs "")
foreach(lib IN LISTS drr_link_libraries)
  if(IS_ABSOLUTE "${lib}")
    get_filename_component(dir "${lib}" DIRECTORY)
    get_filename_component(name "${lib}" NAME_WE)
    string(REGEX REPLACE "^lib" "" name "${name}")
    string(APPEND drr_pc_libs " -L${dir} -l${name}")
  else()
    string(APPEND drr_pc_libs " -l${lib}")
  endif()
endforeach()
configure_file(drr.pc.in ${CMAKE_CURRENT_BINARY_DIR}/drr.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/drr.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
