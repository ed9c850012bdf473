# SPDX-License-Identifier: Apache-2.0
# Registration: images binned for the coarse levels (binning.cpp), the similarity measures
# (similarity.cpp), and drr_register() itself (context_register.cpp) with its optimisers and the
# firmness of its result (optimizer.hpp, nelder_mead.hpp, firmness.hpp: header-only, used there).
# With DRR_WITH_REGISTRATION=OFF none of these is built; registration_off.cpp answers
# drr_register() with DRR_ERR_UNSUPPORTED instead (drr/common/features.hpp).
# Each file is named with a function only it defines (tests/feature_symbols.cmake).
drr_feature(REGISTRATION "drr_register(): similarity measures and optimisers"
  SOURCES
    binning.cpp          "drr::bin_image("
    context_register.cpp "drr::check_register_params("
    similarity.cpp       "drr::similarity("
  OFF registration_off.cpp)
