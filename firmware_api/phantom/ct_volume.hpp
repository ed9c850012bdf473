// SPDX-License-Identifier: Apache-2.0
#pragma once
// A CT volume in host memory: owned voxels, either int16 or float32, with its grid. The phantoms
// fill one (for drr-timing on the target too), the host tools' readers return one.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace drr::ct {

enum class VoxelKind { i16, f32 };

// A 3x3 matrix, row-major. As a volume's direction its columns are the voxel axes i, j, k.
using Matrix3 = std::array<double, 9>;
inline constexpr Matrix3 identity_matrix{1, 0, 0, 0, 1, 0, 0, 0, 1};

inline std::array<double, 3> times(const Matrix3 &m, const std::array<double, 3> &x) {
    return {m[0] * x[0] + m[1] * x[1] + m[2] * x[2], m[3] * x[0] + m[4] * x[1] + m[5] * x[2],
            m[6] * x[0] + m[7] * x[1] + m[8] * x[2]};
}
inline Matrix3 times(const Matrix3 &a, const Matrix3 &b) {
    Matrix3 out{};
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k)
                out[std::size_t(3 * r + c)] += a[std::size_t(3 * r + k)] * b[std::size_t(3 * k + c)];
    return out;
}

struct Volume {
    std::array<int, 3> dims{0, 0, 0};              // voxels along i, j, k
    std::array<double, 3> spacing_mm{1.0, 1.0, 1.0};
    std::array<double, 3> origin_mm{0.0, 0.0, 0.0};  // centre of voxel (0, 0, 0) in the file's frame
    // The voxel axes in the file's frame (MetaImage TransformMatrix, DICOM Image Orientation);
    // for a patient's CT that frame is DICOM's patient frame (LPS).
    Matrix3 direction = identity_matrix;
    std::string patient_position;  // DICOM Patient Position (HFS, FFS, ...) when the file states one
    VoxelKind kind = VoxelKind::i16;
    std::vector<std::int16_t> i16;  // used when kind == i16, i fastest
    std::vector<float> f32;         // used when kind == f32, i fastest

    std::size_t voxel_count() const { return std::size_t(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]); }
    const void *data() const {
        return kind == VoxelKind::i16 ? static_cast<const void *>(i16.data()) : static_cast<const void *>(f32.data());
    }
    // The file-frame point at fractional voxel index (i, j, k).
    std::array<double, 3> point_at(const std::array<double, 3> &index) const {
        std::array<double, 3> along{};
        for (int a = 0; a < 3; ++a) along[a] = index[a] * spacing_mm[a];
        const std::array<double, 3> turned = times(direction, along);
        return {origin_mm[0] + turned[0], origin_mm[1] + turned[1], origin_mm[2] + turned[2]};
    }
    // Centre of the volume box in the file's frame (the default isocentre).
    std::array<double, 3> centre_mm() const {
        return point_at({0.5 * double(dims[0] - 1), 0.5 * double(dims[1] - 1), 0.5 * double(dims[2] - 1)});
    }
};

}  // namespace drr::ct
