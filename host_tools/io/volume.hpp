#pragma once
// A CT volume as the host tools hold it: owned voxels, either int16 or float32.
#include <array>
#include <cstdint>
#include <vector>

namespace drr::io {

enum class VoxelKind { i16, f32 };

struct Volume {
    std::array<int, 3> dims{0, 0, 0};              // voxels along i, j, k
    std::array<double, 3> spacing_mm{1.0, 1.0, 1.0};
    std::array<double, 3> origin_mm{0.0, 0.0, 0.0};  // CT-frame centre of voxel (0, 0, 0)
    VoxelKind kind = VoxelKind::i16;
    std::vector<std::int16_t> i16;  // used when kind == i16, i fastest
    std::vector<float> f32;         // used when kind == f32, i fastest

    std::size_t voxel_count() const { return std::size_t(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]); }
    const void *data() const {
        return kind == VoxelKind::i16 ? static_cast<const void *>(i16.data()) : static_cast<const void *>(f32.data());
    }
    // Centre of the volume box in CT coordinates (the default isocentre).
    std::array<double, 3> centre_mm() const {
        std::array<double, 3> c{};
        for (int a = 0; a < 3; ++a) c[a] = origin_mm[a] + 0.5 * double(dims[a] - 1) * spacing_mm[a];
        return c;
    }
};

}  // namespace drr::io
