# SPDX-License-Identifier: Apache-2.0
# Light fields: the slab's geometry (slab_geometry.cpp), its values (slab_values.cpp), its file
# header, the header's accuracy record and the checksum (slab_header.cpp, slab_accuracy.cpp,
# checksum.cpp), the CT fingerprint a slab is made for (ct_fingerprint.cpp), the quadrilinear row
# kernel (lightfield.cpp) and its AVX2 variant (lightfield_avx2.cpp), and the context's slab calls
# (context_slab.cpp).
# With DRR_WITH_LIGHTFIELD=OFF none of these is built; lightfield_off.cpp answers the C API's slab
# calls with DRR_ERR_UNSUPPORTED instead (drr/common/features.hpp).
# Each file is named with a function only it defines (tests/feature_symbols.cmake).
drr_feature(LIGHTFIELD "Light-field rendering from slabs, the slab calls and formats" RENDERS
  SOURCES
    checksum.cpp        "drr::checksum64("
    context_slab.cpp    "drr::Context::plan_lightfield("
    ct_fingerprint.cpp  "drr::ct_fingerprint(drr::VoxelGrid"
    lightfield.cpp      "drr::lightfield_row("
    lightfield_avx2.cpp "drr::lightfield_detail::avx2_kernel_available("
    slab_accuracy.cpp   "drr::check_slab_accuracy("
    slab_geometry.cpp   "drr::plan_slab_geometry("
    slab_header.cpp     "drr::check_slab_header("
    slab_values.cpp     "drr::slab_values_valid("
  OFF lightfield_off.cpp)
