/* A controller's use of drr.h, compiled as C99: the whole life cycle on a water box, checked
 * against its closed-form line integral. Exit status 0 on success. */
#define _POSIX_C_SOURCE 200112L /* posix_memalign */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drr/drr.h"

#define N 24
#define COLS 5
#define ROWS 5

static int failures = 0;

static void expect(int ok, const char *what) {
    if (!ok) {
        fprintf(stderr, "FAILED: %s\n", what);
        ++failures;
    }
}

int main(void) {
    static int16_t voxels[N * N * N];
    drr_config cfg;
    drr_volume volume;
    drr_view view;
    drr_pose pose = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    drr_context *ctx = NULL;
    const double isocenter[3] = {0.0, 0.0, 0.0};
    float image[COLS * ROWS];
    size_t bytes;
    void *memory;
    int i, j, k, a;

    /* Water box of voxels 4..19 (16 voxels of 1.5 mm = 24 mm) in air. */
    for (k = 0; k < N; ++k)
        for (j = 0; j < N; ++j)
            for (i = 0; i < N; ++i)
                voxels[(k * N + j) * N + i] =
                    (int16_t)((i >= 4 && i < 20 && j >= 4 && j < 20 && k >= 4 && k < 20) ? 0 : -1000);

    memset(&cfg, 0, sizeof cfg);
    cfg.struct_size = sizeof cfg;
    cfg.threads = 2;
    cfg.max_views = 1;
    cfg.max_cols = COLS;
    cfg.max_rows = ROWS;
    cfg.features = DRR_FEATURE_SIDDON;
    bytes = drr_context_size(&cfg);
    expect(bytes > 0, "context size");
    if (posix_memalign(&memory, DRR_CONTEXT_ALIGNMENT, bytes) != 0) return 1;
    expect(drr_context_init(memory, bytes, &cfg, &ctx) == DRR_OK, "init");

    memset(&volume, 0, sizeof volume);
    for (a = 0; a < 3; ++a) {
        volume.dims[a] = N;
        volume.spacing_mm[a] = 1.5;
        volume.origin_mm[a] = -0.5 * (N - 1) * 1.5 + 0.75; /* box 4..19 centred on 0 */
    }
    volume.voxel_type = DRR_VOXEL_I16_HU;
    volume.voxels = voxels;
    expect(drr_set_volume(ctx, &volume, isocenter) == DRR_OK, "set volume");
    expect(drr_view_from_gantry(1000.0, 1500.0, 90.0, COLS, ROWS, 1.0, &view) == DRR_OK, "gantry view");
    expect(drr_set_view(ctx, 0, &view) == DRR_OK, "set view");
    expect(drr_render(ctx, 0, DRR_METHOD_SIDDON, &pose, image, COLS * ROWS) == DRR_OK, "render");
    /* The central ray runs along x through 24 mm of water. */
    expect(fabs(image[2 * COLS + 2] - 0.02 * 24.0) < 1e-6, "central pixel = mu_water * 24 mm");
    expect(drr_render(ctx, 0, DRR_METHOD_TRILINEAR, &pose, image, COLS * ROWS) == DRR_ERR_UNSUPPORTED,
           "trilinear not configured");
    expect(strncmp(drr_status_string(DRR_ERR_UNSUPPORTED), "DRR_ERR_UNSUPPORTED", 19) == 0, "status name");
    expect(drr_version_number() == DRR_VERSION_NUMBER, "version");
    free(memory);
    if (failures == 0) printf("C client: all checks passed\n");
    return failures == 0 ? 0 : 1;
}
