// SPDX-License-Identifier: Apache-2.0
#pragma once
// Plain descriptions of what the core works on: configuration, volume, view, pose.
// They mirror the C API's structs; firmware_api translates one into the other. The limits and
// codes here are drr.h's too: firmware_api/src/drr_api.cpp asserts that the two agree (and why
// they are written twice).
#include <cstddef>
#include <cstdint>

namespace drr {

inline constexpr int max_threads = 256;
inline constexpr int max_views = 64;
inline constexpr int max_detector_pixels = 16384;
inline constexpr std::size_t context_alignment = 64;
inline constexpr double max_coordinate_mm = 1.0e6;
// Columns of a volume's direction are unit and orthogonal within this (DRR_DIRECTION_TOLERANCE).
inline constexpr double direction_tolerance = 1.0e-6;
inline constexpr double max_mu_per_mm = 100.0;      // drr.h: DRR_MAX_MU_PER_MM
inline constexpr double max_mu_water_per_mm = 1.0;  // drr.h: DRR_MAX_MU_WATER_PER_MM
inline constexpr double max_rotation_deg = 360.0;   // drr.h: DRR_MAX_ROTATION_DEG
inline constexpr double max_line_integral = 1.0e9;  // drr.h: DRR_MAX_LINE_INTEGRAL
inline constexpr double min_spacing_mm = 1.0e-3;
inline constexpr double max_trilinear_samples = 4194304.0;
inline constexpr int max_calibration_points = 64;  // drr.h: DRR_MAX_CALIBRATION_POINTS

enum Feature : std::uint32_t {
    feature_siddon = 1u << 0,
    feature_trilinear = 1u << 1,
    feature_lightfield = 1u << 2,
    feature_registration = 1u << 3,
};
inline constexpr std::uint32_t known_features =
    feature_siddon | feature_trilinear | feature_lightfield | feature_registration;

enum class Method : std::int32_t { none = 0, siddon = 1, trilinear = 2, lightfield = 3 };  // none: no method (a stage left out)

enum class VoxelType : std::int32_t { i16_hu = 1, f32_mu = 2 };

struct Config {
    int threads = 1;
    int max_views = 1;
    int max_cols = 1;
    int max_rows = 1;
    std::uint32_t features = 0;
    double trilinear_step_mm = 0.0;  // 0: the volume's smallest spacing
    std::uint64_t slab_buffer_bytes = 0;  // per view, for loaded slabs (light field only)
    int histogram_bins = 0;               // registration: joint histogram bins for mutual information; 0: none
    bool calibration = false;             // room for a calibration curve and its table of mu per HU
};

// One point of a HU-to-attenuation curve (drr_calibration_point).
struct CalibrationPoint {
    double hu;
    double mu_per_mm;
};

inline constexpr double default_mu_water_per_mm = 0.02;
inline constexpr double default_air_threshold_hu = -900.0;

struct VolumeDesc {
    int dims[3] = {0, 0, 0};
    double spacing_mm[3] = {0, 0, 0};
    double origin_mm[3] = {0, 0, 0};
    VoxelType voxel_type = VoxelType::i16_hu;
    const void *voxels = nullptr;
    double mu_water_per_mm = 0.0;   // 0: default_mu_water_per_mm
    double air_threshold_hu = 0.0;  // 0: default_air_threshold_hu
    double direction[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};  // all zero: the identity
    const CalibrationPoint *calibration = nullptr;      // nullptr: the linear formula
    int calibration_points = 0;
};

struct ViewDesc {
    double source_mm[3];
    double detector_center_mm[3];
    double detector_u[3];
    double detector_v[3];
    double pixel_mm[2];
    int cols;
    int rows;
};

struct Pose {
    double rx_deg, ry_deg, rz_deg;
    double tx_mm, ty_mm, tz_mm;
};

}  // namespace drr
