# SPDX-License-Identifier: Apache-2.0
# The Python package drr: the module drr._drr (pybind11 over drr.h and the tools' Session, linked
# with the static libdrr this build makes with the project's flags: the bits of the C calls) and the
# package's Python files beside it in ${CMAKE_BINARY_DIR}/python/drr, so that
# PYTHONPATH=build/python /usr/bin/python3 -c 'import drr' works from the build folder.
pybind11_add_module(drr_python MODULE NO_EXTRAS drr_module.cpp context.cpp couch.cpp radiographs.cpp readers.cpp register.cpp slabs.cpp values.cpp views.cpp)
# The readers (readers.cpp) are the tools' own (common/ct_input, common/scene), whose libraries are
# then built position independent, to be linked into the module.
target_link_libraries(drr_python PRIVATE drr_session drr_tool_common)
set_target_properties(drr_tool_common drr_io drr_phantom drr_machine PROPERTIES POSITION_INDEPENDENT_CODE ON)
set(drr_python_dir ${CMAKE_BINARY_DIR}/python/drr)
set_target_properties(drr_python PROPERTIES OUTPUT_NAME _drr LIBRARY_OUTPUT_DIRECTORY ${drr_python_dir})
file(GLOB drr_python_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/drr/*.py)
foreach(file IN LISTS drr_python_files)
  get_filename_component(name ${file} NAME)
  configure_file(${file} ${drr_python_dir}/${name} COPYONLY)
endforeach()

# Installed by CMake, not pip: pip's build isolation fetches setuptools from PyPI, which an offline
# clinic machine cannot reach, and with one build system the module links the library built with
# the flags that give the same bits as the controller's. Where: relative to CMAKE_INSTALL_PREFIX,
# lib/python3.11/dist-packages, which for the default prefix /usr/local is the folder Debian's
# python3 looks in for what is installed locally (site.getsitepackages()); /usr/lib/python3 is
# dpkg's own. `cmake --install --component python` installs the package alone.
set(DRR_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages" CACHE PATH
    "where cmake --install puts the package drr (relative: under CMAKE_INSTALL_PREFIX)")
install(TARGETS drr_python LIBRARY DESTINATION ${DRR_PYTHON_INSTALL_DIR}/drr COMPONENT python)
install(FILES ${drr_python_files} DESTINATION ${DRR_PYTHON_INSTALL_DIR}/drr COMPONENT python)
