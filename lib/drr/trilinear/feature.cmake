# SPDX-License-Identifier: Apache-2.0
# Fixed-step trilinear ray casting: the one-ray reference in double (trilinear.cpp), the packet
# kernel that renders (trilinear_packet.cpp, its body in trilinear_kernel.hpp) and the same kernel
# compiled for AVX2, chosen at run time (trilinear_packet_avx2.cpp).
# With DRR_WITH_TRILINEAR=OFF none of these files is built (drr/common/features.hpp).
# Each file is named with a function only it defines (tests/feature_symbols.cmake).
drr_feature(TRILINEAR "Fixed-step trilinear ray casting" RENDERS
  SOURCES
    trilinear.cpp               "drr::trilinear_line_integral("
    trilinear_packet.cpp        "drr::prepare_trilinear_fan("
    trilinear_packet_avx2.cpp   "drr::trilinear_detail::avx2_kernel_available(")
