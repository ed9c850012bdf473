/* SPDX-License-Identifier: Apache-2.0 */
/* A controller's use of drr.h, compiled as C99: the whole life cycle on a water box, checked
 * against its closed-form line integral, then a light slab built, streamed into the context in
 * chunks and rendered from. Exit status 0 on success. */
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

/* Builds view 0's slab with the builder context `builder`, then streams it into `ctx` in small
 * chunks, as a controller reading its storage would, and renders the identity pose from it. */
static void light_field_client(drr_context *builder, drr_context *ctx, float *image) {
    drr_search_space search = {{-1, -1, -1, -1, -1, -1}, {1, 1, 1, 1, 1, 1}};
    drr_slab_info info;
    drr_slab_accuracy accuracy;
    drr_pose identity = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    unsigned char *blob = NULL;
    size_t slice, blob_bytes, at;
    int32_t iu, iv;

    expect(drr_slab_plan(builder, 0, &search, 8.0, 1.0 * 1000.0 / 1500.0, DRR_SLAB_F32, &info) == DRR_OK,
           "slab plan");
    slice = (size_t)info.s.count * (size_t)info.t.count;
    blob_bytes = DRR_SLAB_HEADER_BYTES + (size_t)info.payload_bytes;
    if (posix_memalign((void **)&blob, DRR_SLAB_ALIGNMENT, blob_bytes) != 0) return;
    for (iu = 0; iu < info.u.count; ++iu)
        for (iv = 0; iv < info.v.count; ++iv) {
            float *out = (float *)(blob + DRR_SLAB_HEADER_BYTES) + ((size_t)iu * info.v.count + iv) * slice;
            expect(drr_slab_render_slice(builder, &info, iu, iv, out, slice) == DRR_OK, "slab slice");
        }
    expect(drr_slab_checksum(blob + DRR_SLAB_HEADER_BYTES, (size_t)info.payload_bytes, &info.payload_checksum) ==
               DRR_OK,
           "payload checksum");
    expect(drr_slab_write_header(&info, blob, DRR_SLAB_HEADER_BYTES) == DRR_OK, "slab header");
    /* The accuracy record a commissioning record shows: none yet, then what a builder measured. */
    memset(&accuracy, 0, sizeof accuracy);
    accuracy.struct_size = sizeof accuracy;
    expect(drr_slab_read_accuracy(blob, DRR_SLAB_HEADER_BYTES, &accuracy) == DRR_OK && accuracy.poses == 0,
           "slab not measured");
    accuracy.poses = 1;
    accuracy.reference_method = DRR_METHOD_SIDDON;
    accuracy.psnr_median_db = accuracy.psnr_worst_db = 50.0;
    accuracy.rmse_median = accuracy.rmse_worst = accuracy.max_abs_error = 0.01;
    accuracy.area_elsewhere = accuracy.top_elsewhere = 1.0;
    expect(drr_slab_write_accuracy(&accuracy, blob, DRR_SLAB_HEADER_BYTES) == DRR_OK, "accuracy written");
    accuracy.psnr_median_db = 0.0;
    expect(drr_slab_read_accuracy(blob, DRR_SLAB_HEADER_BYTES, &accuracy) == DRR_OK && accuracy.psnr_median_db == 50.0,
           "accuracy read back");

    expect(drr_slab_load_begin(ctx, 0, blob_bytes) == DRR_OK, "load begin");
    for (at = 0; at < blob_bytes; at += 1000)
        expect(drr_slab_load_chunk(ctx, 0, blob + at, blob_bytes - at < 1000 ? blob_bytes - at : 1000) == DRR_OK,
               "load chunk");
    expect(drr_slab_load_end(ctx, 0) == DRR_OK, "load end");
    free(blob); /* the context holds its own copy */
    expect(drr_render(ctx, 0, DRR_METHOD_LIGHTFIELD, &identity, image, COLS * ROWS) == DRR_OK, "light-field render");
    /* At the identity pose the central pixel's ray is a slab sample: the whole 24 mm of water. */
    expect(fabs(image[2 * COLS + 2] - 0.02 * 24.0) < 1e-6, "light-field central pixel = mu_water * 24 mm");
    identity.ty_mm = 500.0;
    expect(drr_render(ctx, 0, DRR_METHOD_LIGHTFIELD, &identity, image, COLS * ROWS) == DRR_ERR_RANGE,
           "pose outside the slab");
    /* Along the beam (gantry 90: x) into the detector: rays may stay in the slab, but its
     * whole-line integrals are no longer this pose's source-to-pixel DRR. */
    identity.ty_mm = 0.0;
    identity.tx_mm = -490.0;
    expect(drr_render(ctx, 0, DRR_METHOD_LIGHTFIELD, &identity, image, COLS * ROWS) == DRR_ERR_RANGE,
           "tissue across the detector plane");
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

    /* A feature-trimmed build (drr_compiled_features()) without Siddon: nothing here runs; ctest
     * reports the test as skipped (SKIP_RETURN_CODE 77). Without light fields, the second part. */
    if ((drr_compiled_features() & DRR_FEATURE_SIDDON) == 0) {
        printf("C client: skipped, this build has no DRR_FEATURE_SIDDON\n");
        return 77;
    }
    memset(&cfg, 0, sizeof cfg);
    cfg.struct_size = sizeof cfg;
    cfg.threads = 2;
    cfg.max_views = 1;
    cfg.max_cols = COLS;
    cfg.max_rows = ROWS;
    cfg.features = DRR_FEATURE_SIDDON;
    cfg.calibration = 1; /* room for a calibration curve */
    bytes = drr_context_size(&cfg);
    expect(bytes > 0, "context size");
    if (posix_memalign(&memory, DRR_CONTEXT_ALIGNMENT, bytes) != 0) return 1;
    expect(drr_context_init(memory, bytes, &cfg, &ctx) == DRR_OK, "init");

    memset(&volume, 0, sizeof volume);
    volume.struct_size = sizeof volume;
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
    /* The clinic's beam from C: a calibration curve (0 HU -> 0.019 per mm), the volume's axes
     * turned (i -> z, j -> x, k -> y: the centred cube is the same cube) and a beam-hardening
     * polynomial on the view. */
    {
        static const drr_calibration_point curve[2] = {{-1000.0, 0.0}, {0.0, 0.019}};
        drr_view_output out;
        double mu = 0.0, p = 0.019 * 24.0;
        volume.calibration = curve;
        volume.calibration_points = 2;
        volume.direction[1] = volume.direction[5] = volume.direction[6] = 1.0; /* rows 010, 001, 100 */
        expect(drr_set_volume(ctx, &volume, isocenter) == DRR_OK, "calibrated, turned volume");
        memset(&out, 0, sizeof out);
        out.struct_size = sizeof out;
        out.mapping = DRR_MAPPING_POLYNOMIAL;
        out.count = 2;
        out.coefficients[0] = 0.9;
        out.coefficients[1] = -0.01;
        expect(drr_set_view_output(ctx, 0, &out) == DRR_OK, "view output");
        expect(drr_render(ctx, 0, DRR_METHOD_SIDDON, &pose, image, COLS * ROWS) == DRR_OK, "render through the curve");
        expect(fabs(image[2 * COLS + 2] - (0.9 * p - 0.01 * p * p)) < 1e-5, "central pixel = mapped curve mu * 24 mm");
        expect(drr_calibrated_mu(curve, 2, -500.0, &mu) == DRR_OK && fabs(mu - 0.0095) < 1e-12, "curve at -500 HU");
        volume.calibration = NULL; /* the plain volume again, for the light-field part */
        volume.calibration_points = 0;
        memset(volume.direction, 0, sizeof volume.direction);
    }
    free(memory);

    if ((drr_compiled_features() & DRR_FEATURE_LIGHTFIELD) == 0) {
        printf("C client: light-field part skipped, this build has no DRR_FEATURE_LIGHTFIELD\n");
    } else {
        /* A host-side builder context and the controller's light-field-only context. */
        drr_context *builder = NULL, *controller = NULL;
        void *builder_memory, *controller_memory;
        cfg.features = DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD;
        bytes = drr_context_size(&cfg);
        if (posix_memalign(&builder_memory, DRR_CONTEXT_ALIGNMENT, bytes) != 0) return 1;
        expect(drr_context_init(builder_memory, bytes, &cfg, &builder) == DRR_OK, "builder init");
        cfg.features = DRR_FEATURE_LIGHTFIELD;
        cfg.slab_buffer_bytes = 1u << 22;
        bytes = drr_context_size(&cfg);
        if (posix_memalign(&controller_memory, DRR_CONTEXT_ALIGNMENT, bytes) != 0) return 1;
        expect(drr_context_init(controller_memory, bytes, &cfg, &controller) == DRR_OK, "controller init");
        expect(drr_set_volume(builder, &volume, isocenter) == DRR_OK && drr_set_view(builder, 0, &view) == DRR_OK &&
                   drr_set_volume(controller, &volume, isocenter) == DRR_OK &&
                   drr_set_view(controller, 0, &view) == DRR_OK,
               "light-field contexts set up");
        light_field_client(builder, controller, image);
        free(builder_memory);
        free(controller_memory);
    }
    if (failures == 0) printf("C client: all checks passed\n");
    return failures == 0 ? 0 : 1;
}
