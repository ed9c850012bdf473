/* SPDX-License-Identifier: Apache-2.0 */
/* An example controller built against the installed package (find_package(drr) or pkg-config):
 * one context in memory sized once, a CT, two imagers at +-45 degrees, an "X-ray" pair taken
 * at a couch error, and the registration that finds the correction. All memory is set up before
 * the first DRR; nothing after that allocates. Exit status 0 when the pose is found and the
 * versions agree. The build passes what the package says of itself, DRR_PACKAGE_VERSION (the
 * package's version string), DRR_PACKAGE_SLAB_FORMAT_VERSION and DRR_PACKAGE_FEATURES (the names
 * of the features it was built with), which must equal what drr.h and the linked library say. */
#define _POSIX_C_SOURCE 200112L /* posix_memalign */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <drr/drr.h>

#define N 48 /* CT voxels a side, 4 mm */
#define VIEWS 2
#define COLS 64
#define ROWS 64

#define STR_(x) #x
#define STR(x) STR_(x)
#define HEADER_VERSION STR(DRR_VERSION_MAJOR) "." STR(DRR_VERSION_MINOR) "." STR(DRR_VERSION_PATCH)

static int16_t ct[N * N * N];
static float xray[VIEWS][COLS * ROWS];

static int ok(drr_status status, const char *call) {
    if (status == DRR_OK) return 1;
    fprintf(stderr, "%s: %s\n", call, drr_status_string(status));
    return 0;
}

/* A water cylinder along z with an off-centre bone block and an air pocket: asymmetric, so every
 * pose parameter shows in the images. */
static void make_ct(void) {
    int i, j, k;
    for (k = 0; k < N; ++k)
        for (j = 0; j < N; ++j)
            for (i = 0; i < N; ++i) {
                const double x = (i - 0.5 * (N - 1)) * 4.0, y = (j - 0.5 * (N - 1)) * 4.0,
                             z = (k - 0.5 * (N - 1)) * 4.0;
                int16_t hu = -1000;
                if (x * x + y * y < 80.0 * 80.0 && fabs(z) < 80.0) hu = 0;
                if (fabs(x - 25.0) < 15.0 && fabs(y + 10.0) < 20.0 && fabs(z - 20.0) < 35.0) hu = 900;
                if (fabs(x + 30.0) < 10.0 && fabs(y - 30.0) < 10.0 && fabs(z + 30.0) < 15.0) hu = -800;
                ct[(k * N + j) * N + i] = hu;
            }
}

/* The names of the features the linked library holds, as the package writes them. */
static void compiled_feature_names(char *out, size_t size) {
    static const char *const names[4] = {"siddon", "trilinear", "lightfield", "registration"};
    static const uint32_t bits[4] = {DRR_FEATURE_SIDDON, DRR_FEATURE_TRILINEAR, DRR_FEATURE_LIGHTFIELD,
                                     DRR_FEATURE_REGISTRATION};
    int k;
    out[0] = '\0';
    for (k = 0; k < 4; ++k)
        if ((drr_compiled_features() & bits[k]) != 0 && strlen(out) + strlen(names[k]) + 2 <= size) {
            if (out[0] != '\0') strcat(out, " ");
            strcat(out, names[k]);
        }
}

static int versions_agree(drr_context *ctx) {
    drr_slab_info info;
    unsigned char header[DRR_SLAB_HEADER_BYTES];
    drr_search_space search = {{-1, -1, -1, -1, -1, -1}, {1, 1, 1, 1, 1, 1}};
    char features[64];
    int agree = 1;
    printf("drr.h %s (%d), library %u, package %s; slab format: drr.h %d, package %d", HEADER_VERSION,
           DRR_VERSION_NUMBER, (unsigned)drr_version_number(), DRR_PACKAGE_VERSION, DRR_SLAB_FORMAT_VERSION,
           DRR_PACKAGE_SLAB_FORMAT_VERSION);
    agree &= drr_version_number() == DRR_VERSION_NUMBER;
    agree &= strcmp(DRR_PACKAGE_VERSION, HEADER_VERSION) == 0;
    agree &= DRR_PACKAGE_SLAB_FORMAT_VERSION == DRR_SLAB_FORMAT_VERSION;
    compiled_feature_names(features, sizeof features);
    printf("; features: package \"%s\", library \"%s\"", DRR_PACKAGE_FEATURES, features);
    agree &= strcmp(DRR_PACKAGE_FEATURES, features) == 0;
    /* The slab format the library writes: plan a slab header and read it back. */
    if (!ok(drr_slab_plan(ctx, 0, &search, 20.0, 4.0, DRR_SLAB_F32, &info), "drr_slab_plan") ||
        !ok(drr_slab_write_header(&info, header, sizeof header), "drr_slab_write_header") ||
        !ok(drr_slab_read_header(header, sizeof header, &info), "drr_slab_read_header"))
        return 0;
    printf(", library writes %u\n", (unsigned)info.version);
    agree &= info.version == DRR_SLAB_FORMAT_VERSION;
    if (!agree) fprintf(stderr, "versions disagree\n");
    return agree;
}

int main(void) {
    const double iso[3] = {0.0, 0.0, 0.0};
    const drr_pose couch_error = {1.5, -1.0, 2.0, 3.0, -2.0, 4.0}, identity = {0, 0, 0, 0, 0, 0};
    const float *radiographs[VIEWS];
    drr_config cfg;
    drr_volume volume;
    drr_register_params params;
    drr_register_result result;
    drr_context *ctx = NULL;
    void *memory = NULL;
    size_t bytes;
    double worst = 0.0;
    int v, k;

    /* Init: the configuration fixes the memory, asked for once. */
    memset(&cfg, 0, sizeof cfg);
    cfg.struct_size = sizeof cfg;
    cfg.threads = 2;
    cfg.max_views = VIEWS;
    cfg.max_cols = COLS;
    cfg.max_rows = ROWS;
    cfg.features = DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD | DRR_FEATURE_REGISTRATION;
    bytes = drr_context_size(&cfg);
    if (bytes == 0 || posix_memalign(&memory, DRR_CONTEXT_ALIGNMENT, bytes) != 0) return 1;
    if (!ok(drr_context_init(memory, bytes, &cfg, &ctx), "drr_context_init")) return 1;
    printf("context: %lu bytes\n", (unsigned long)bytes);

    make_ct();
    memset(&volume, 0, sizeof volume);
    volume.struct_size = sizeof volume;
    for (k = 0; k < 3; ++k) {
        volume.dims[k] = N;
        volume.spacing_mm[k] = 4.0;
        volume.origin_mm[k] = -0.5 * (N - 1) * 4.0;
    }
    volume.voxel_type = DRR_VOXEL_I16_HU;
    volume.voxels = ct;
    if (!ok(drr_set_volume(ctx, &volume, iso), "drr_set_volume")) return 1;
    for (v = 0; v < VIEWS; ++v) {
        drr_view view;
        if (!ok(drr_view_from_gantry(1000.0, 1500.0, v == 0 ? 45.0 : -45.0, COLS, ROWS, 5.0, &view),
                "drr_view_from_gantry") ||
            !ok(drr_set_view(ctx, v, &view), "drr_set_view"))
            return 1;
    }
    if (!versions_agree(ctx)) return 1;

    /* The X-rays: here DRRs at the couch error; on a couch, the imagers' frames. */
    for (v = 0; v < VIEWS; ++v) {
        if (!ok(drr_render(ctx, v, DRR_METHOD_SIDDON, &couch_error, xray[v], COLS * ROWS), "drr_render")) return 1;
        radiographs[v] = xray[v];
    }

    /* Registration from the planned pose, within +-5 degrees and +-10 mm. */
    memset(&params, 0, sizeof params);
    params.struct_size = sizeof params;
    params.measure = DRR_MEASURE_NCC;
    params.method = DRR_METHOD_SIDDON;
    params.views = VIEWS;
    for (k = 0; k < 6; ++k) {
        params.search.lo[k] = k < 3 ? -5.0 : -10.0;
        params.search.hi[k] = k < 3 ? 5.0 : 10.0;
        params.initial_step[k] = 2.0;
        params.final_step[k] = 0.05;
    }
    params.optimizer = DRR_OPTIMIZER_BEST_NEIGHBOUR;
    params.levels = 2;
    params.max_evaluations = 600;
    if (!ok(drr_register(ctx, radiographs, &params, &identity, &result), "drr_register")) return 1;

    {
        const double found[6] = {result.pose.rx_deg, result.pose.ry_deg, result.pose.rz_deg,
                                 result.pose.tx_mm,  result.pose.ty_mm,  result.pose.tz_mm};
        const double truth[6] = {couch_error.rx_deg, couch_error.ry_deg, couch_error.rz_deg,
                                 couch_error.tx_mm,  couch_error.ty_mm,  couch_error.tz_mm};
        for (k = 0; k < 6; ++k) worst = fmax(worst, fabs(found[k] - truth[k]));
        printf(
            "couch correction: rx %.2f ry %.2f rz %.2f deg, tx %.2f ty %.2f tz %.2f mm "
            "(outcome %d, %d evaluations, worst error %.3f)\n",
            found[0], found[1], found[2], found[3], found[4], found[5], (int)result.outcome, (int)result.evaluations,
            worst);
    }
    free(memory);
    return result.outcome == DRR_REGISTER_CONVERGED && worst < 0.25 ? 0 : 1;
}
