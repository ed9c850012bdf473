# Checks that libdrr holds the code of exactly the features it was built with (ctest
# feature_symbols): for each feature, functions that only its code defines are in the library's
# symbol table when DRR_WITH_<feature> is on, and none of them when it is off.
# Usage: cmake -DNM=nm -DLIBRARY=libdrr.a -DWITH_SIDDON=ON|OFF ... -P feature_symbols.cmake
# The markers are demangled names (nm -C); a full build checks that each still exists, so a
# renamed function fails here instead of passing unseen.
set(markers_SIDDON "drr::siddon_line_integral(" "drr::plan_siddon_walk(" "drr::siddon_hu_packet_sums("
                   "drr::siddon_image_row(")
set(markers_TRILINEAR "drr::trilinear_line_integral(" "drr::prepare_trilinear_fan(" "drr::trilinear_image_row(")
set(markers_LIGHTFIELD "drr::lightfield_row(" "drr::checksum64(" "drr::ct_fingerprint(drr::VoxelGrid"
                      "drr::check_slab_header(" "drr::Context::plan_lightfield(")
set(markers_REGISTRATION "drr::similarity(" "drr::bin_image(" "drr::sobel_image(" "drr::check_register_params(")

execute_process(COMMAND ${NM} -C --defined-only ${LIBRARY} OUTPUT_VARIABLE symbols RESULT_VARIABLE nm_status
                ERROR_VARIABLE nm_errors)
if(NOT nm_status EQUAL 0)
  message(FATAL_ERROR "${NM} ${LIBRARY} failed: ${nm_errors}")
endif()

set(failures 0)
foreach(feature IN ITEMS SIDDON TRILINEAR LIGHTFIELD REGISTRATION)
  foreach(marker IN LISTS markers_${feature})
    string(FIND "${symbols}" "${marker}" at)
    if(WITH_${feature} AND at EQUAL -1)
      message(SEND_ERROR "${feature} is built in, but ${marker}...) is not in ${LIBRARY}")
      math(EXPR failures "${failures} + 1")
    elseif(NOT WITH_${feature} AND NOT at EQUAL -1)
      message(SEND_ERROR "${feature} is left out, but ${marker}...) is in ${LIBRARY}")
      math(EXPR failures "${failures} + 1")
    endif()
  endforeach()
  if(WITH_${feature})
    message(STATUS "${feature}: in (all its markers found)")
  else()
    message(STATUS "${feature}: left out (none of its markers found)")
  endif()
endforeach()
if(failures GREATER 0)
  message(FATAL_ERROR "${failures} marker(s) wrong")
endif()
