// SPDX-License-Identifier: Apache-2.0
#pragma once
// A drr_config with the fields every test and fuzz target sets (the rest zero): one place, free
// of doctest so that the fuzz targets can use it too.
#include <cstring>

#include "drr/drr.h"

namespace drr::test {

inline drr_config make_config(int threads, int max_views, int cols, int rows, uint32_t features) {
    drr_config cfg;
    std::memset(&cfg, 0, sizeof cfg);
    cfg.struct_size = sizeof(drr_config);
    cfg.threads = threads;
    cfg.max_views = max_views;
    cfg.max_cols = cols;
    cfg.max_rows = rows;
    cfg.features = features;
    return cfg;
}

}  // namespace drr::test
