// The C API: translates drr.h's structs to the core's types and statuses, nothing more.
#include "drr/drr.h"

#include "core/context.hpp"
#include "core/geometry.hpp"
#include "core/types.hpp"

namespace {

using drr::Status;

static_assert(DRR_OK == int(Status::ok) && DRR_ERR_ARGUMENT == int(Status::argument) &&
                  DRR_ERR_MEMORY == int(Status::memory) && DRR_ERR_ALIGNMENT == int(Status::alignment) &&
                  DRR_ERR_STATE == int(Status::state) && DRR_ERR_RANGE == int(Status::range) &&
                  DRR_ERR_FORMAT == int(Status::format) && DRR_ERR_MISMATCH == int(Status::mismatch) &&
                  DRR_ERR_UNSUPPORTED == int(Status::unsupported) &&
                  DRR_ERR_NOT_FINITE == int(Status::not_finite) && DRR_ERR_GEOMETRY == int(Status::geometry) &&
                  DRR_ERR_CAPACITY == int(Status::capacity) && DRR_ERR_INTERNAL == int(Status::internal),
              "C status codes and core statuses must agree");
static_assert(DRR_FEATURE_SIDDON == drr::feature_siddon && DRR_FEATURE_TRILINEAR == drr::feature_trilinear,
              "feature bits must agree");
static_assert(DRR_METHOD_SIDDON == int(drr::Method::siddon) && DRR_METHOD_TRILINEAR == int(drr::Method::trilinear),
              "methods must agree");
static_assert(DRR_VOXEL_I16_HU == int(drr::VoxelType::i16_hu) && DRR_VOXEL_F32_MU == int(drr::VoxelType::f32_mu),
              "voxel types must agree");
static_assert(DRR_CONTEXT_ALIGNMENT == drr::context_alignment && DRR_MAX_THREADS == drr::max_threads &&
                  DRR_MAX_VIEWS == drr::max_views && DRR_MAX_DETECTOR_PIXELS == drr::max_detector_pixels &&
                  DRR_MAX_COORDINATE_MM == drr::max_coordinate_mm && DRR_MIN_SPACING_MM == drr::min_spacing_mm &&
                  DRR_MAX_TRILINEAR_SAMPLES == drr::max_trilinear_samples,
              "limits must agree");

static_assert(DRR_DEFAULT_MU_WATER_PER_MM == drr::default_mu_water_per_mm &&
                  DRR_DEFAULT_AIR_THRESHOLD_HU == drr::default_air_threshold_hu,
              "defaults must agree");

drr_status to_c(Status status) { return drr_status(status); }

// Reads a C config; false when it is absent or of another struct size.
bool to_core(const drr_config *cfg, drr::Config *out) {
    if (cfg == nullptr || cfg->struct_size != sizeof(drr_config)) return false;
    out->threads = cfg->threads;
    out->max_views = cfg->max_views;
    out->max_cols = cfg->max_cols;
    out->max_rows = cfg->max_rows;
    out->features = cfg->features;
    out->trilinear_step_mm = cfg->trilinear_step_mm;
    return true;
}

drr::VolumeDesc to_core(const drr_volume &v) {
    drr::VolumeDesc out;
    for (int a = 0; a < 3; ++a) {
        out.dims[a] = v.dims[a];
        out.spacing_mm[a] = v.spacing_mm[a];
        out.origin_mm[a] = v.origin_mm[a];
    }
    out.voxel_type = drr::VoxelType(v.voxel_type);
    out.voxels = v.voxels;
    out.mu_water_per_mm = v.mu_water_per_mm;
    out.air_threshold_hu = v.air_threshold_hu;
    return out;
}

// drr_view and drr::ViewDesc have the same fields; this copies either into the other.
template <typename To, typename From>
To copy_view(const From &v) {
    To out;
    for (int a = 0; a < 3; ++a) {
        out.source_mm[a] = v.source_mm[a];
        out.detector_center_mm[a] = v.detector_center_mm[a];
        out.detector_u[a] = v.detector_u[a];
        out.detector_v[a] = v.detector_v[a];
    }
    out.pixel_mm[0] = v.pixel_mm[0];
    out.pixel_mm[1] = v.pixel_mm[1];
    out.cols = v.cols;
    out.rows = v.rows;
    return out;
}

drr::Context *core(drr_context *ctx) { return reinterpret_cast<drr::Context *>(ctx); }

}  // namespace

extern "C" {

const char *drr_status_string(drr_status status) {
    switch (status) {
    case DRR_OK: return "DRR_OK: success";
    case DRR_ERR_ARGUMENT: return "DRR_ERR_ARGUMENT: NULL pointer, zero or negative size, or unknown value";
    case DRR_ERR_MEMORY: return "DRR_ERR_MEMORY: buffer too small";
    case DRR_ERR_ALIGNMENT: return "DRR_ERR_ALIGNMENT: context memory not 64-byte aligned";
    case DRR_ERR_STATE: return "DRR_ERR_STATE: call out of order (no context, volume or view yet)";
    case DRR_ERR_RANGE: return "DRR_ERR_RANGE: pose outside the covered range";
    case DRR_ERR_FORMAT: return "DRR_ERR_FORMAT: data is not in a valid format";
    case DRR_ERR_MISMATCH: return "DRR_ERR_MISMATCH: data made for another CT or geometry";
    case DRR_ERR_UNSUPPORTED: return "DRR_ERR_UNSUPPORTED: feature compiled out or not configured";
    case DRR_ERR_NOT_FINITE: return "DRR_ERR_NOT_FINITE: NaN or infinity in the input";
    case DRR_ERR_GEOMETRY: return "DRR_ERR_GEOMETRY: degenerate geometry (detector axes, source on detector plane)";
    case DRR_ERR_CAPACITY: return "DRR_ERR_CAPACITY: more than the configuration planned for";
    case DRR_ERR_INTERNAL: return "DRR_ERR_INTERNAL: internal error";
    default: return "unknown drr_status";
    }
}

uint32_t drr_version_number(void) { return DRR_VERSION_NUMBER; }

size_t drr_context_size(const drr_config *cfg) {
    drr::Config config;
    drr::Layout layout;
    if (!to_core(cfg, &config) || drr::plan_layout(config, &layout) != Status::ok) return 0;
    return layout.total;
}

drr_status drr_context_init(void *memory, size_t bytes, const drr_config *cfg, drr_context **out) {
    drr::Config config;
    if (out == nullptr || !to_core(cfg, &config)) return DRR_ERR_ARGUMENT;
    drr::Context *context = nullptr;
    const Status status = drr::Context::init(memory, bytes, config, &context);
    if (status == Status::ok) *out = reinterpret_cast<drr_context *>(context);
    return to_c(status);
}

drr_status drr_set_volume(drr_context *ctx, const drr_volume *volume, const double isocenter_ct_mm[3]) {
    if (!drr::Context::is_valid(core(ctx))) return DRR_ERR_STATE;
    if (volume == nullptr || isocenter_ct_mm == nullptr) return DRR_ERR_ARGUMENT;
    return to_c(core(ctx)->set_volume(to_core(*volume), isocenter_ct_mm));
}

drr_status drr_set_view(drr_context *ctx, int32_t index, const drr_view *view) {
    if (!drr::Context::is_valid(core(ctx))) return DRR_ERR_STATE;
    if (view == nullptr) return DRR_ERR_ARGUMENT;
    return to_c(core(ctx)->set_view(index, copy_view<drr::ViewDesc>(*view)));
}

drr_status drr_view_from_gantry(double sad_mm, double sid_mm, double gantry_deg, int32_t cols, int32_t rows,
                                double pixel_mm, drr_view *out) {
    if (out == nullptr) return DRR_ERR_ARGUMENT;
    drr::ViewDesc view;
    const Status status = drr::view_from_gantry(sad_mm, sid_mm, gantry_deg, cols, rows, pixel_mm, &view);
    if (status != Status::ok) return to_c(status);
    *out = copy_view<drr_view>(view);
    return DRR_OK;
}

drr_status drr_render(drr_context *ctx, int32_t view, int32_t method, const drr_pose *pose, float *image,
                      size_t image_len) {
    if (!drr::Context::is_valid(core(ctx))) return DRR_ERR_STATE;
    if (pose == nullptr || image == nullptr) return DRR_ERR_ARGUMENT;
    const drr::Pose p{pose->rx_deg, pose->ry_deg, pose->rz_deg, pose->tx_mm, pose->ty_mm, pose->tz_mm};
    return to_c(core(ctx)->render(view, drr::Method(method), p, image, image_len));
}

}  // extern "C"
