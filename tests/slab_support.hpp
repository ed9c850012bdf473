// SPDX-License-Identifier: Apache-2.0
#pragma once
// Helpers for the light-field tests that drive the library through drr.h alone
// (test_slab_format.cpp, test_slab_render.cpp): one small scene, slabs built as drr-slab builds
// them (plan, slices, checksum, header), and comparisons of slab headers and images.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <utility>
#include <vector>

#include <doctest/doctest.h>

#include "api_support.hpp"
#include "drr/drr.h"

namespace drr::test::lightfield {

inline constexpr float sentinel = 12345.0f;
inline constexpr uint32_t lightfield_features = DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD;

// The scene: a 32^3 phantom of 2 mm voxels (64 mm across) in front of a short-throw imager whose
// 48 x 40 pixels of 3 mm (144 x 120 mm) hold its 1.5x-magnified shadow at every pose searched.
inline constexpr int phantom_n = 32;
inline constexpr double spacing_mm = 2.0;
inline constexpr double sad_mm = 300.0, sid_mm = 450.0;
inline constexpr int detector_cols = 48, detector_rows = 40;
inline constexpr double pitch_mm = 3.0;
inline constexpr int max_side = 64;  // configured detector room: other detectors fit too
// Sampling: a detector pixel projected to the isocentre plane (2 mm) on the image plane, so that
// at the identity pose every pixel's ray is a slab sample; coarse on the focal plane, as a pose's
// rays all pass near its source.
inline constexpr double image_mm = pitch_mm * sad_mm / sid_mm;
inline constexpr double focal_mm = 8.0;
inline constexpr drr_search_space search_space = {{-2, -2, -2, -3, -3, -3}, {2, 2, 2, 3, 3, 3}};
inline constexpr drr_pose identity = {0, 0, 0, 0, 0, 0};
// Poses inside the search space: a corner and two inside it.
inline constexpr drr_pose inside_poses[] = {{1.5, -1.0, 0.7, 2.0, -1.5, 2.5},
                                 {-2.0, 2.0, -2.0, -3.0, 3.0, -3.0},
                                 {0.3, 0.2, -0.4, 0.5, -0.25, 1.0}};

// Bytes at a DRR_SLAB_ALIGNMENT-aligned address; copies are aligned too.
class Blob {
public:
    explicit Blob(std::size_t size = 0)
        : size_(size),
          data_(static_cast<unsigned char *>(std::aligned_alloc(DRR_SLAB_ALIGNMENT, (size / 64 + 1) * 64))) {
        REQUIRE(data_ != nullptr);
    }
    Blob(const Blob &other) : Blob(other.size_) { std::memcpy(data(), other.data(), size_); }
    Blob &operator=(const Blob &other) {
        Blob copy(other);
        std::swap(size_, copy.size_);
        std::swap(data_, copy.data_);
        return *this;
    }
    Blob(Blob &&) noexcept = default;
    Blob &operator=(Blob &&) noexcept = default;
    ~Blob() = default;

    unsigned char *data() { return data_.get(); }
    const unsigned char *data() const { return data_.get(); }
    std::size_t size() const { return size_; }

private:
    struct Free {
        void operator()(unsigned char *p) const { std::free(p); }
    };
    std::size_t size_;
    std::unique_ptr<unsigned char, Free> data_;
};

// A slab blob and the header it carries.
struct Slab {
    drr_slab_info info;
    Blob blob;

    const float *samples() const { return reinterpret_cast<const float *>(blob.data() + DRR_SLAB_HEADER_BYTES); }
};

// What a scene differs in from the default one.
struct Setup {
    // One thread unless a case is about threads: "Light field: slabs and images are bitwise the
    // same for 1 and 3 threads" covers those. (Where fewer cores run than threads, OpenMP's
    // spin-waiting makes every parallel call cost milliseconds, and these cases make many.)
    int threads = 1;
    int max_views = 1;
    uint32_t features = lightfield_features;
    uint64_t slab_buffer_bytes = 0;
    double gantry_deg = 0.0;
    int cols = detector_cols;
    double isocenter[3] = {0.0, 0.0, 0.0};
    bool other_ct = false;  // one voxel of the phantom changed
};

inline drr_config config_of(const Setup &setup) {
    drr_config cfg = make_config(setup.threads, setup.max_views, max_side, max_side, setup.features);
    cfg.slab_buffer_bytes = setup.slab_buffer_bytes;
    return cfg;
}

inline std::vector<int16_t> phantom_of(const Setup &setup) {
    std::vector<int16_t> voxels = textured_phantom(phantom_n);
    const std::size_t centre = (std::size_t(phantom_n / 2) * phantom_n + phantom_n / 2) * phantom_n + phantom_n / 2;
    if (setup.other_ct) voxels[centre] = int16_t(voxels[centre] + 100);
    return voxels;
}

// A context with the CT set and every view set to the one imager.
struct Scene {
    Setup setup;
    std::vector<int16_t> voxels;
    drr_volume volume;
    drr_view view{};
    ContextMemory mem;

    explicit Scene(const Setup &s = Setup{})
        : setup(s),
          voxels(phantom_of(s)),
          volume(describe_volume(phantom_n, spacing_mm, DRR_VOXEL_I16_HU, voxels.data())),
          mem(config_of(s)) {
        REQUIRE(drr_set_volume(mem.ctx, &volume, setup.isocenter) == DRR_OK);
        REQUIRE(drr_view_from_gantry(sad_mm, sid_mm, setup.gantry_deg, setup.cols, detector_rows, pitch_mm, &view) ==
                DRR_OK);
        for (int v = 0; v < setup.max_views; ++v) REQUIRE(drr_set_view(mem.ctx, v, &view) == DRR_OK);
    }

    drr_context *ctx() { return mem.ctx; }
    std::size_t pixels() const { return std::size_t(view.cols) * std::size_t(view.rows); }

    drr_slab_info plan(int32_t value_type = DRR_SLAB_F32) const {
        drr_slab_info info;
        REQUIRE(drr_slab_plan(mem.ctx, 0, &search_space, focal_mm, image_mm, value_type, &info) == DRR_OK);
        return info;
    }

    std::vector<float> render(int32_t method, const drr_pose &pose, int view_index = 0) {
        std::vector<float> image(pixels(), sentinel);
        const drr_status status = drr_render(mem.ctx, view_index, method, &pose, image.data(), image.size());
        REQUIRE_MESSAGE(status == DRR_OK, drr_status_string(status));
        return image;
    }
};

inline std::size_t slice_samples(const drr_slab_info &info) {
    return std::size_t(info.s.count) * std::size_t(info.t.count);
}
inline std::size_t slab_samples(const drr_slab_info &info) {
    return std::size_t(info.u.count) * std::size_t(info.v.count) * slice_samples(info);
}

// Every slice of a planned slab as float32, in payload order: slice (iu, iv) at
// ((iu * v.count + iv) * t.count) * s.count.
inline std::vector<float> render_slices(drr_context *ctx, const drr_slab_info &info) {
    const std::size_t slice = slice_samples(info);
    std::vector<float> samples(slab_samples(info));
    for (int iu = 0; iu < info.u.count; ++iu)
        for (int iv = 0; iv < info.v.count; ++iv) {
            const std::size_t at = (std::size_t(iu) * std::size_t(info.v.count) + std::size_t(iv)) * slice;
            REQUIRE(drr_slab_render_slice(ctx, &info, iu, iv, samples.data() + at, slice) == DRR_OK);
        }
    return samples;
}

// Header + payload; the payload's checksum goes into the header.
inline Slab make_slab(drr_slab_info info, const void *payload, std::size_t bytes) {
    REQUIRE(bytes == info.payload_bytes);
    Slab slab{info, Blob(DRR_SLAB_HEADER_BYTES + bytes)};
    std::memcpy(slab.blob.data() + DRR_SLAB_HEADER_BYTES, payload, bytes);
    REQUIRE(drr_slab_checksum(payload, bytes, &slab.info.payload_checksum) == DRR_OK);
    REQUIRE(drr_slab_write_header(&slab.info, slab.blob.data(), DRR_SLAB_HEADER_BYTES) == DRR_OK);
    return slab;
}

// The float32 slab of the scene's view 0, built on the scene's own context.
inline Slab build_slab(Scene &scene) {
    const drr_slab_info info = scene.plan();
    const std::vector<float> samples = render_slices(scene.ctx(), info);
    return make_slab(info, samples.data(), samples.size() * sizeof(float));
}

// The same blob with its header rewritten (valid checksum) after `change` edits the header info.
template <typename Change>
Slab rewritten(const Slab &slab, Change change) {
    Slab out = slab;
    change(out.info);
    REQUIRE(drr_slab_write_header(&out.info, out.blob.data(), DRR_SLAB_HEADER_BYTES) == DRR_OK);
    return out;
}

inline bool same_floats(const std::vector<float> &a, const std::vector<float> &b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// A render that must be refused with `expected` and leave every pixel of the image alone.
inline void expect_render_refused(drr_context *ctx, int view, int32_t method, const drr_pose &pose,
                                  std::size_t pixels, drr_status expected, const char *what) {
    std::vector<float> image(pixels, sentinel);
    const drr_status got = drr_render(ctx, view, method, &pose, image.data(), image.size());
    CHECK_MESSAGE(got == expected, what, ": got ", drr_status_string(got));
    CHECK_MESSAGE(std::all_of(image.begin(), image.end(), [](float x) { return x == sentinel; }), what,
                  ": image written");
}

// Bitwise equality of every field of two slab infos (their padding aside).
template <typename T>
bool same_bits(const T &a, const T &b) {
    return std::memcmp(&a, &b, sizeof(T)) == 0;
}
inline bool same_axis(const drr_slab_axis &a, const drr_slab_axis &b) {
    return same_bits(a.first_mm, b.first_mm) && same_bits(a.step_mm, b.step_mm) && a.count == b.count;
}
inline bool same_view(const drr_view &a, const drr_view &b) {
    return same_bits(a.source_mm, b.source_mm) && same_bits(a.detector_center_mm, b.detector_center_mm) &&
           same_bits(a.detector_u, b.detector_u) && same_bits(a.detector_v, b.detector_v) &&
           same_bits(a.pixel_mm, b.pixel_mm) && a.cols == b.cols && a.rows == b.rows;
}
inline void check_same_info(const drr_slab_info &a, const drr_slab_info &b) {
    CHECK(a.version == b.version);
    CHECK(a.value_type == b.value_type);
    CHECK(same_bits(a.scale, b.scale));
    CHECK(same_bits(a.search.lo, b.search.lo));
    CHECK(same_bits(a.search.hi, b.search.hi));
    CHECK(same_bits(a.focal_mm, b.focal_mm));
    CHECK(same_bits(a.image_mm, b.image_mm));
    CHECK(same_view(a.view, b.view));
    CHECK(same_bits(a.isocenter_ct_mm, b.isocenter_ct_mm));
    CHECK(a.ct_fingerprint == b.ct_fingerprint);
    CHECK(same_bits(a.normal, b.normal));
    CHECK(same_bits(a.axis_u, b.axis_u));
    CHECK(same_bits(a.axis_v, b.axis_v));
    CHECK(same_bits(a.focal_origin_mm, b.focal_origin_mm));
    CHECK(same_bits(a.image_origin_mm, b.image_origin_mm));
    CHECK(same_axis(a.u, b.u));
    CHECK(same_axis(a.v, b.v));
    CHECK(same_axis(a.s, b.s));
    CHECK(same_axis(a.t, b.t));
    CHECK(a.payload_bytes == b.payload_bytes);
    CHECK(a.payload_checksum == b.payload_checksum);
    CHECK(a.shard_index == b.shard_index);
    CHECK(a.shard_count == b.shard_count);
}

using Vec = std::array<double, 3>;
inline Vec operator+(const Vec &a, const Vec &b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec operator-(const Vec &a, const Vec &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec operator*(double k, const Vec &a) { return {k * a[0], k * a[1], k * a[2]}; }
inline double dot(const Vec &a, const Vec &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec vec(const double *p) { return {p[0], p[1], p[2]}; }

// Where the identity pose's ray of pixel (a, b) crosses the image plane, in (s, t) mm: at the
// identity pose x_ct = x_room + isocentre.
inline std::array<double, 2> identity_pixel_on_image_plane(const drr_slab_info &info, int a, int b) {
    const drr_view &view = info.view;
    const Vec iso = vec(info.isocenter_ct_mm);
    const Vec source = vec(view.source_mm) + iso;
    const Vec pixel = vec(view.detector_center_mm) + iso +
                      ((a - 0.5 * (view.cols - 1)) * view.pixel_mm[0]) * vec(view.detector_u) +
                      ((b - 0.5 * (view.rows - 1)) * view.pixel_mm[1]) * vec(view.detector_v);
    const Vec normal = vec(info.normal), origin = vec(info.image_origin_mm);
    const Vec hit = source + (dot(normal, origin - source) / dot(normal, pixel - source)) * (pixel - source);
    return {dot(vec(info.axis_u), hit - origin), dot(vec(info.axis_v), hit - origin)};
}

inline double last_mm(const drr_slab_axis &axis) { return axis.first_mm + (axis.count - 1) * axis.step_mm; }

// The sample index at `mm` along an axis, which must be (to rounding) a sample.
inline int sample_at(const drr_slab_axis &axis, double mm) {
    const double k = (mm - axis.first_mm) / axis.step_mm;
    REQUIRE(std::abs(k - std::round(k)) < 1e-9);
    return int(std::lround(k));
}

inline double largest(const std::vector<float> &image) { return double(*std::max_element(image.begin(), image.end())); }

inline double rmse(const std::vector<float> &a, const std::vector<float> &b) {
    double squared = 0;
    for (std::size_t p = 0; p < a.size(); ++p) squared += double(a[p] - b[p]) * double(a[p] - b[p]);
    return std::sqrt(squared / double(a.size()));
}

// IEEE binary16 of a finite float, rounded to nearest even (the slab's F16 values).
inline uint16_t to_half(float f) {
    uint32_t x;
    std::memcpy(&x, &f, sizeof x);
    const uint32_t sign = (x >> 16) & 0x8000u;
    x &= 0x7fffffffu;
    if (x >= 0x477ff000u) return uint16_t(sign | 0x7c00u);  // rounds beyond 65504: infinity
    if (x < 0x38800000u) {                                   // below 2^-14: a subnormal half (or 0, or 2^-14)
        float magnitude;
        std::memcpy(&magnitude, &x, sizeof magnitude);
        return uint16_t(sign | uint32_t(std::nearbyint(magnitude * 16777216.0f)));  // units of 2^-24, ties even
    }
    uint32_t h = (((x >> 23) - 112u) << 10) | ((x >> 13) & 0x3ffu);
    const uint32_t rest = x & 0x1fffu;
    if (rest > 0x1000u || (rest == 0x1000u && (h & 1u) != 0)) ++h;  // a carry moves into the exponent
    return uint16_t(sign | h);
}

// The same bytes with bit 6 of byte `at` flipped.
inline Blob with_byte_flipped(const Blob &blob, std::size_t at) {
    Blob out = blob;
    out.data()[at] ^= 0x40;
    return out;
}

}  // namespace drr::test::lightfield
