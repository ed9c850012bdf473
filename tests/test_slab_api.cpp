// Light fields through drr.h alone: slabs built as drr-slab builds them (plan, slices, checksum,
// header), attached borrowed or loaded in chunks, checked against the CT, isocentre and view,
// rendered against Siddon; every refusal with its own status, leaving state and outputs alone.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <utility>
#include <vector>

#include "api_support.hpp"

using namespace drr::test;

namespace {

constexpr float sentinel = 12345.0f;
constexpr uint32_t lightfield_features = DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD;

// The scene: a 32^3 phantom of 2 mm voxels (64 mm across) in front of a short-throw imager whose
// 48 x 40 pixels of 3 mm (144 x 120 mm) hold its 1.5x-magnified shadow at every pose searched.
constexpr int phantom_n = 32;
constexpr double spacing_mm = 2.0;
constexpr double sad_mm = 300.0, sid_mm = 450.0;
constexpr int detector_cols = 48, detector_rows = 40;
constexpr double pitch_mm = 3.0;
constexpr int max_side = 64;  // configured detector room: other detectors fit too
// Sampling: a detector pixel projected to the isocentre plane (2 mm) on the image plane, so that
// at the identity pose every pixel's ray is a slab sample; coarse on the focal plane, as a pose's
// rays all pass near its source.
constexpr double image_mm = pitch_mm * sad_mm / sid_mm;
constexpr double focal_mm = 8.0;
const drr_search_space search_space = {{-2, -2, -2, -3, -3, -3}, {2, 2, 2, 3, 3, 3}};
constexpr drr_pose identity = {0, 0, 0, 0, 0, 0};
// Poses inside the search space: a corner and two inside it.
const drr_pose inside_poses[] = {{1.5, -1.0, 0.7, 2.0, -1.5, 2.5},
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

drr_config config_of(const Setup &setup) {
    drr_config cfg = make_config(setup.threads, setup.max_views, max_side, max_side, setup.features);
    cfg.slab_buffer_bytes = setup.slab_buffer_bytes;
    return cfg;
}

std::vector<int16_t> phantom_of(const Setup &setup) {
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

std::size_t slice_samples(const drr_slab_info &info) { return std::size_t(info.s.count) * std::size_t(info.t.count); }
std::size_t slab_samples(const drr_slab_info &info) {
    return std::size_t(info.u.count) * std::size_t(info.v.count) * slice_samples(info);
}

// Every slice of a planned slab as float32, in payload order: slice (iu, iv) at
// ((iu * v.count + iv) * t.count) * s.count.
std::vector<float> render_slices(drr_context *ctx, const drr_slab_info &info) {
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
Slab make_slab(drr_slab_info info, const void *payload, std::size_t bytes) {
    REQUIRE(bytes == info.payload_bytes);
    Slab slab{info, Blob(DRR_SLAB_HEADER_BYTES + bytes)};
    std::memcpy(slab.blob.data() + DRR_SLAB_HEADER_BYTES, payload, bytes);
    REQUIRE(drr_slab_checksum(payload, bytes, &slab.info.payload_checksum) == DRR_OK);
    REQUIRE(drr_slab_write_header(&slab.info, slab.blob.data(), DRR_SLAB_HEADER_BYTES) == DRR_OK);
    return slab;
}

// The float32 slab of the scene's view 0, built on the scene's own context.
Slab build_slab(Scene &scene) {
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

bool same_floats(const std::vector<float> &a, const std::vector<float> &b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// A render that must be refused with `expected` and leave every pixel of the image alone.
void expect_render_refused(drr_context *ctx, int view, int32_t method, const drr_pose &pose, std::size_t pixels,
                           drr_status expected, const char *what) {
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
bool same_axis(const drr_slab_axis &a, const drr_slab_axis &b) {
    return same_bits(a.first_mm, b.first_mm) && same_bits(a.step_mm, b.step_mm) && a.count == b.count;
}
bool same_view(const drr_view &a, const drr_view &b) {
    return same_bits(a.source_mm, b.source_mm) && same_bits(a.detector_center_mm, b.detector_center_mm) &&
           same_bits(a.detector_u, b.detector_u) && same_bits(a.detector_v, b.detector_v) &&
           same_bits(a.pixel_mm, b.pixel_mm) && a.cols == b.cols && a.rows == b.rows;
}
void check_same_info(const drr_slab_info &a, const drr_slab_info &b) {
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
Vec operator+(const Vec &a, const Vec &b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec operator-(const Vec &a, const Vec &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec operator*(double k, const Vec &a) { return {k * a[0], k * a[1], k * a[2]}; }
double dot(const Vec &a, const Vec &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec vec(const double *p) { return {p[0], p[1], p[2]}; }

// Where the identity pose's ray of pixel (a, b) crosses the image plane, in (s, t) mm: at the
// identity pose x_ct = x_room + isocentre.
std::array<double, 2> identity_pixel_on_image_plane(const drr_slab_info &info, int a, int b) {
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

double last_mm(const drr_slab_axis &axis) { return axis.first_mm + (axis.count - 1) * axis.step_mm; }

// The sample index at `mm` along an axis, which must be (to rounding) a sample.
int sample_at(const drr_slab_axis &axis, double mm) {
    const double k = (mm - axis.first_mm) / axis.step_mm;
    REQUIRE(std::abs(k - std::round(k)) < 1e-9);
    return int(std::lround(k));
}

double largest(const std::vector<float> &image) { return double(*std::max_element(image.begin(), image.end())); }

double rmse(const std::vector<float> &a, const std::vector<float> &b) {
    double squared = 0;
    for (std::size_t p = 0; p < a.size(); ++p) squared += double(a[p] - b[p]) * double(a[p] - b[p]);
    return std::sqrt(squared / double(a.size()));
}

// IEEE binary16 of a finite float, rounded to nearest even (the slab's F16 values).
uint16_t to_half(float f) {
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

}  // namespace

TEST_CASE("Slab header: drr_slab_read_header gives back what drr_slab_write_header was given") {
    Scene scene;
    const Slab slab = build_slab(scene);
    const drr_slab_info &info = slab.info;

    // The plan: what it was built for, planes as drr.h describes them, a payload of float32.
    uint64_t fingerprint = 0;
    REQUIRE(drr_ct_fingerprint(scene.ctx(), &fingerprint) == DRR_OK);
    CHECK(info.version == DRR_SLAB_FORMAT_VERSION);
    CHECK(info.value_type == DRR_SLAB_F32);
    CHECK(info.scale == 1.0);
    CHECK(same_bits(info.search, search_space));
    CHECK(info.focal_mm == focal_mm);
    CHECK(info.image_mm == image_mm);
    CHECK(same_view(info.view, scene.view));
    CHECK(same_bits(info.isocenter_ct_mm, scene.setup.isocenter));
    CHECK(info.ct_fingerprint == fingerprint);
    CHECK(same_bits(info.axis_u, scene.view.detector_u));
    CHECK(same_bits(info.axis_v, scene.view.detector_v));
    CHECK(dot(vec(info.normal), vec(scene.view.detector_center_mm) - vec(scene.view.source_mm)) > 0.0);
    CHECK(std::abs(dot(vec(info.normal), vec(info.axis_u))) < 1e-12);
    CHECK(std::abs(dot(vec(info.normal), vec(info.axis_v))) < 1e-12);
    // At the identity pose x_ct = x_room + isocentre: the source and the isocentre in the CT frame.
    for (int a = 0; a < 3; ++a) {
        CHECK(info.focal_origin_mm[a] == scene.view.source_mm[a] + scene.setup.isocenter[a]);
        CHECK(info.image_origin_mm[a] == scene.setup.isocenter[a]);
    }
    CHECK(info.payload_bytes == slab_samples(info) * sizeof(float));
    CHECK(info.shard_index == 0);
    CHECK(info.shard_count == 1);
    uint64_t sum = 0;
    REQUIRE(drr_slab_checksum(slab.samples(), info.payload_bytes, &sum) == DRR_OK);
    CHECK(info.payload_checksum == sum);
    CHECK(sum != 0);

    drr_slab_info read;
    REQUIRE(drr_slab_read_header(slab.blob.data(), DRR_SLAB_HEADER_BYTES, &read) == DRR_OK);
    check_same_info(read, info);
    // Writing what was read gives the same bytes: nothing is lost or normalised on the way.
    std::vector<unsigned char> again(DRR_SLAB_HEADER_BYTES);
    REQUIRE(drr_slab_write_header(&read, again.data(), again.size()) == DRR_OK);
    CHECK(std::memcmp(again.data(), slab.blob.data(), DRR_SLAB_HEADER_BYTES) == 0);

    SUBCASE("reading refuses a short, foreign, newer or corrupt header, and leaves *out alone") {
        const auto refused = [&](const unsigned char *bytes, std::size_t size, drr_status expected, const char *what) {
            drr_slab_info out;
            std::memset(&out, 0xa5, sizeof out);
            drr_slab_info before;
            std::memcpy(&before, &out, sizeof out);
            const drr_status got = drr_slab_read_header(bytes, size, &out);
            CHECK_MESSAGE(got == expected, what, ": got ", drr_status_string(got));
            CHECK_MESSAGE(std::memcmp(&out, &before, sizeof out) == 0, what, ": *out written");
        };
        std::vector<unsigned char> header(slab.blob.data(), slab.blob.data() + DRR_SLAB_HEADER_BYTES);
        refused(header.data(), DRR_SLAB_HEADER_BYTES - 1, DRR_ERR_TRUNCATED, "short");
        std::vector<unsigned char> bad = header;
        bad[0] ^= 0x01;
        refused(bad.data(), bad.size(), DRR_ERR_FORMAT, "magic");
        bad = header;
        bad[8] = uint8_t(DRR_SLAB_FORMAT_VERSION + 1);
        refused(bad.data(), bad.size(), DRR_ERR_VERSION, "version");
        bad = header;
        bad[300] ^= 0x10;
        refused(bad.data(), bad.size(), DRR_ERR_CHECKSUM, "header byte");
        // No alignment is needed to read a header.
        std::vector<unsigned char> shifted(DRR_SLAB_HEADER_BYTES + 1);
        std::memcpy(shifted.data() + 1, header.data(), DRR_SLAB_HEADER_BYTES);
        drr_slab_info out;
        CHECK(drr_slab_read_header(shifted.data() + 1, DRR_SLAB_HEADER_BYTES, &out) == DRR_OK);
    }
    SUBCASE("writing refuses an inconsistent header or a short buffer, and leaves the buffer alone") {
        std::vector<unsigned char> out(DRR_SLAB_HEADER_BYTES, 0x5a);
        const std::vector<unsigned char> before = out;
        drr_slab_info bad = info;
        bad.payload_bytes += 4;
        CHECK(drr_slab_write_header(&bad, out.data(), out.size()) == DRR_ERR_FORMAT);
        bad = info;
        bad.normal[0] += 0.5;  // not unit
        CHECK(drr_slab_write_header(&bad, out.data(), out.size()) == DRR_ERR_FORMAT);
        CHECK(drr_slab_write_header(&info, out.data(), out.size() - 1) == DRR_ERR_MEMORY);
        CHECK(out == before);
    }
}

TEST_CASE("Light field: at the identity pose each pixel is its slab sample, inside the search space close to Siddon") {
    for (double gantry : {0.0, 30.0}) {
        CAPTURE(gantry);
        Setup setup;
        setup.gantry_deg = gantry;
        Scene scene(setup);
        const Slab slab = build_slab(scene);
        const drr_slab_info &info = slab.info;
        REQUIRE(drr_attach_slab(scene.ctx(), 0, slab.blob.data(), slab.blob.size()) == DRR_OK);

        // The identity pose's source is focal sample u = v = 0; its pixels lie on the image lattice
        // that pixel (0, 0) anchors, one image sample per pixel.
        const std::vector<float> image = scene.render(DRR_METHOD_LIGHTFIELD, identity);
        const int iu = sample_at(info.u, 0.0), iv = sample_at(info.v, 0.0);
        const std::array<double, 2> anchor = identity_pixel_on_image_plane(info, 0, 0);
        const int s0 = sample_at(info.s, anchor[0]), t0 = sample_at(info.t, anchor[1]);
        const float *slice = slab.samples() + (std::size_t(iu) * std::size_t(info.v.count) + std::size_t(iv)) *
                                                  slice_samples(info);
        for (int b = 0; b < scene.view.rows; ++b)
            for (int a = 0; a < scene.view.cols; ++a) {
                const std::size_t sample = std::size_t(t0 + b) * std::size_t(info.s.count) + std::size_t(s0 + a);
                REQUIRE(image[std::size_t(b) * std::size_t(scene.view.cols) + std::size_t(a)] == slice[sample]);
            }
        // The slab's whole lines hold the same chords as Siddon's source-to-pixel segments.
        const std::vector<float> exact = scene.render(DRR_METHOD_SIDDON, identity);
        const double top = largest(exact);
        CHECK(top > 0.5);  // a real image: rays cross some 40 mm of water-like tissue (0.02 per mm) and bone
        for (std::size_t p = 0; p < image.size(); ++p) REQUIRE(std::abs(image[p] - exact[p]) <= 1e-5 * top);

        // Off the lattice, quadrilinear interpolation blurs what varies within a sample: this
        // phantom's texture changes from voxel to voxel (2 mm, the image sampling) and its bone and
        // lung have sharp edges. Measured: RMSE 0.8 to 1.6 % of the image maximum, where shifting
        // the pose by one image sample changes Siddon's image by 5.4 to 6.6 %. So the bound: an
        // RMSE under a third of what a one-sample misplacement costs (a light field that maps rays
        // one sample off fails it), and under 2.5 % of the maximum.
        for (const drr_pose &pose : inside_poses) {
            CAPTURE(pose.rx_deg);
            const std::vector<float> light = scene.render(DRR_METHOD_LIGHTFIELD, pose);
            const std::vector<float> siddon = scene.render(DRR_METHOD_SIDDON, pose);
            drr_pose moved = pose;
            moved.tx_mm += image_mm;
            const double one_sample_off = rmse(siddon, scene.render(DRR_METHOD_SIDDON, moved));
            const double error = rmse(light, siddon);
            CHECK(error < one_sample_off / 3.0);
            CHECK(error < 0.025 * largest(siddon));
        }
    }
}

TEST_CASE("Light field: slabs and images are bitwise the same for 1 and 3 threads") {
    Setup one_thread, three_threads;
    one_thread.threads = 1;
    three_threads.threads = 3;
    Scene one(one_thread), three(three_threads);
    const Slab built_by_one = build_slab(one), built_by_three = build_slab(three);
    REQUIRE(built_by_one.blob.size() == built_by_three.blob.size());
    CHECK(std::memcmp(built_by_one.blob.data(), built_by_three.blob.data(), built_by_one.blob.size()) == 0);

    REQUIRE(drr_attach_slab(one.ctx(), 0, built_by_one.blob.data(), built_by_one.blob.size()) == DRR_OK);
    REQUIRE(drr_attach_slab(three.ctx(), 0, built_by_one.blob.data(), built_by_one.blob.size()) == DRR_OK);
    CHECK(same_floats(one.render(DRR_METHOD_LIGHTFIELD, identity), three.render(DRR_METHOD_LIGHTFIELD, identity)));
    for (const drr_pose &pose : inside_poses)
        CHECK(same_floats(one.render(DRR_METHOD_LIGHTFIELD, pose), three.render(DRR_METHOD_LIGHTFIELD, pose)));
}

namespace {

// An attach that must be refused with `expected`: the context stays byte for byte as it was, so
// the slab attached before still renders `image` at `pose`.
void expect_attach_refused(Scene &scene, const void *blob, std::size_t bytes, drr_status expected,
                           const drr_pose &pose, const std::vector<float> &image, const char *what) {
    const std::vector<unsigned char> before = scene.mem.snapshot();
    const drr_status got = drr_attach_slab(scene.ctx(), 0, blob, bytes);
    CHECK_MESSAGE(got == expected, what, ": got ", drr_status_string(got));
    CHECK_MESSAGE(scene.mem.snapshot() == before, what, ": context changed");
    CHECK_MESSAGE(same_floats(scene.render(DRR_METHOD_LIGHTFIELD, pose), image), what, ": earlier slab lost");
}

void expect_attach_refused(Scene &scene, const Blob &blob, drr_status expected, const drr_pose &pose,
                           const std::vector<float> &image, const char *what) {
    expect_attach_refused(scene, blob.data(), blob.size(), expected, pose, image, what);
}

// The slab of a scene that differs from the default one in `change`.
template <typename Change>
Slab slab_of_other_scene(Change change) {
    Setup setup;
    change(setup);
    Scene other(setup);
    return build_slab(other);
}

Blob with_byte_flipped(const Blob &blob, std::size_t at) {
    Blob out = blob;
    out.data()[at] ^= 0x40;
    return out;
}

}  // namespace

TEST_CASE("Attach: each bad slab has its own status, and the slab attached before stays") {
    Scene scene;
    const Slab good = build_slab(scene);
    REQUIRE(drr_attach_slab(scene.ctx(), 0, good.blob.data(), good.blob.size()) == DRR_OK);
    const drr_pose &pose = inside_poses[0];
    const std::vector<float> image = scene.render(DRR_METHOD_LIGHTFIELD, pose);
    const Blob &blob = good.blob;

    // Arguments.
    expect_attach_refused(scene, nullptr, blob.size(), DRR_ERR_ARGUMENT, pose, image, "NULL slab");
    CHECK(drr_attach_slab(scene.ctx(), 1, blob.data(), blob.size()) == DRR_ERR_CAPACITY);
    CHECK(drr_attach_slab(scene.ctx(), -1, blob.data(), blob.size()) == DRR_ERR_ARGUMENT);

    // Short or corrupt blobs.
    expect_attach_refused(scene, blob.data(), DRR_SLAB_HEADER_BYTES - 1, DRR_ERR_TRUNCATED, pose, image,
                          "shorter than a header");
    expect_attach_refused(scene, blob.data(), 0, DRR_ERR_TRUNCATED, pose, image, "no bytes");
    expect_attach_refused(scene, blob.data(), blob.size() - 1, DRR_ERR_TRUNCATED, pose, image, "payload cut short");
    expect_attach_refused(scene, blob.data(), DRR_SLAB_HEADER_BYTES, DRR_ERR_TRUNCATED, pose, image,
                          "header alone");
    expect_attach_refused(scene, with_byte_flipped(blob, 0), DRR_ERR_FORMAT, pose, image, "magic");
    expect_attach_refused(scene, with_byte_flipped(blob, 7), DRR_ERR_FORMAT, pose, image, "magic, last byte");
    Blob newer = blob;
    const uint32_t version = DRR_SLAB_FORMAT_VERSION + 1;
    for (int i = 0; i < 4; ++i) newer.data()[8 + i] = uint8_t(version >> (8 * i));  // little-endian
    expect_attach_refused(scene, newer, DRR_ERR_VERSION, pose, image, "format version");
    Blob oldest = blob;
    std::memset(oldest.data() + 8, 0, 4);
    expect_attach_refused(scene, oldest, DRR_ERR_VERSION, pose, image, "format version 0");
    // Any other header byte, up to and into the checksum itself; bytes past the fields too.
    for (std::size_t at : {std::size_t(16), std::size_t(333), std::size_t(900),
                           std::size_t(DRR_SLAB_HEADER_BYTES - 9), std::size_t(DRR_SLAB_HEADER_BYTES - 8),
                           std::size_t(DRR_SLAB_HEADER_BYTES - 1)}) {
        CAPTURE(at);
        expect_attach_refused(scene, with_byte_flipped(blob, at), DRR_ERR_CHECKSUM, pose, image, "header byte");
    }
    for (std::size_t at : {std::size_t(DRR_SLAB_HEADER_BYTES), DRR_SLAB_HEADER_BYTES + good.info.payload_bytes / 2,
                           blob.size() - 1}) {
        CAPTURE(at);
        expect_attach_refused(scene, with_byte_flipped(blob, at), DRR_ERR_CHECKSUM, pose, image, "payload byte");
    }
    // A whole slab at an address off DRR_SLAB_ALIGNMENT.
    Blob room(blob.size() + DRR_SLAB_ALIGNMENT);
    for (std::size_t offset : {std::size_t(1), std::size_t(4), std::size_t(DRR_SLAB_ALIGNMENT / 2)}) {
        CAPTURE(offset);
        std::memcpy(room.data() + offset, blob.data(), blob.size());
        expect_attach_refused(scene, room.data() + offset, blob.size(), DRR_ERR_ALIGNMENT, pose, image,
                              "misaligned");
    }

    // Valid slabs made for another scene.
    expect_attach_refused(scene, slab_of_other_scene([](Setup &s) { s.other_ct = true; }).blob, DRR_ERR_MISMATCH,
                          pose, image, "another CT");
    expect_attach_refused(scene, slab_of_other_scene([](Setup &s) { s.gantry_deg = 10.0; }).blob, DRR_ERR_MISMATCH,
                          pose, image, "another gantry angle");
    expect_attach_refused(scene, slab_of_other_scene([](Setup &s) { s.cols = detector_cols + 2; }).blob,
                          DRR_ERR_MISMATCH, pose, image, "another detector");
    expect_attach_refused(scene, slab_of_other_scene([](Setup &s) { s.isocenter[0] = 1.0; }).blob,
                          DRR_ERR_MISMATCH, pose, image, "another isocentre");

    // Headers rewritten with a valid checksum: consistent by themselves, not this view's planes.
    const auto refused_rewrite = [&](auto change, const char *what) {
        const Slab bad = rewritten(good, change);
        drr_slab_info read;
        REQUIRE(drr_slab_read_header(bad.blob.data(), bad.blob.size(), &read) == DRR_OK);
        expect_attach_refused(scene, bad.blob, DRR_ERR_MISMATCH, pose, image, what);
    };
    refused_rewrite(
        [](drr_slab_info &i) {
            for (double &x : i.normal) x = -x;
        },
        "reversed normal");
    refused_rewrite([](drr_slab_info &i) { std::swap(i.axis_u, i.axis_v); }, "swapped plane axes");
    refused_rewrite([](drr_slab_info &i) { i.focal_origin_mm[0] += 0.5; }, "focal plane moved");
    refused_rewrite([](drr_slab_info &i) { i.image_origin_mm[2] += 0.5; }, "image plane moved");
    refused_rewrite([](drr_slab_info &i) { i.view.pixel_mm[1] *= 1.01; }, "view of other pixels");
    refused_rewrite([](drr_slab_info &i) { i.isocenter_ct_mm[1] += 0.01; }, "other isocentre");
    refused_rewrite([](drr_slab_info &i) { i.ct_fingerprint ^= 1; }, "other fingerprint");

    // A shard is a valid slab file, but only whole slabs attach.
    for (int shard = 0; shard < 2; ++shard) {
        CAPTURE(shard);
        const uint64_t slices = uint64_t(good.info.u.count) * uint64_t(good.info.v.count);
        const uint64_t first = slices * uint64_t(shard) / 2, end = slices * uint64_t(shard + 1) / 2;
        drr_slab_info info = good.info;
        info.shard_index = shard;
        info.shard_count = 2;
        info.payload_bytes = (end - first) * slice_samples(info) * sizeof(float);
        const Slab part = make_slab(info, good.samples() + first * slice_samples(info), info.payload_bytes);
        drr_slab_info read;
        REQUIRE(drr_slab_read_header(part.blob.data(), part.blob.size(), &read) == DRR_OK);
        CHECK(read.shard_count == 2);
        expect_attach_refused(scene, part.blob, DRR_ERR_FORMAT, pose, image, "shard");
    }

    // And after all that the good slab attaches again.
    CHECK(drr_attach_slab(scene.ctx(), 0, blob.data(), blob.size()) == DRR_OK);
    CHECK(same_floats(scene.render(DRR_METHOD_LIGHTFIELD, pose), image));
}

TEST_CASE("Light-field calls out of order or outside the configuration") {
    Scene scene;
    const std::size_t pixels = scene.pixels();
    expect_render_refused(scene.ctx(), 0, DRR_METHOD_LIGHTFIELD, identity, pixels, DRR_ERR_STATE, "no slab yet");
    const Slab slab = build_slab(scene);
    const Blob &blob = slab.blob;

    SUBCASE("a light-field render checks its buffer and pose as any render does") {
        REQUIRE(drr_attach_slab(scene.ctx(), 0, blob.data(), blob.size()) == DRR_OK);
        expect_render_refused(scene.ctx(), 0, DRR_METHOD_LIGHTFIELD, identity, pixels - 1, DRR_ERR_MEMORY,
                              "image one pixel short");
        drr_pose nan_pose = identity;
        nan_pose.tz_mm = std::nan("");
        expect_render_refused(scene.ctx(), 0, DRR_METHOD_LIGHTFIELD, nan_pose, pixels, DRR_ERR_NOT_FINITE, "NaN pose");
        expect_render_refused(scene.ctx(), 1, DRR_METHOD_LIGHTFIELD, identity, pixels, DRR_ERR_CAPACITY, "view 1");
    }

    SUBCASE("without DRR_FEATURE_LIGHTFIELD every light-field call is unsupported") {
        Setup setup;
        setup.features = DRR_FEATURE_SIDDON;
        Scene plain(setup);
        drr_context *ctx = plain.ctx();
        CHECK(drr_attach_slab(ctx, 0, blob.data(), blob.size()) == DRR_ERR_UNSUPPORTED);
        expect_render_refused(ctx, 0, DRR_METHOD_LIGHTFIELD, identity, pixels, DRR_ERR_UNSUPPORTED,
                              "light field not configured");
        drr_slab_info info;
        CHECK(drr_slab_plan(ctx, 0, &search_space, focal_mm, image_mm, DRR_SLAB_F32, &info) == DRR_ERR_UNSUPPORTED);
        std::vector<float> slice(slice_samples(slab.info), sentinel);
        CHECK(drr_slab_render_slice(ctx, &slab.info, 0, 0, slice.data(), slice.size()) == DRR_ERR_UNSUPPORTED);
        CHECK(std::all_of(slice.begin(), slice.end(), [](float x) { return x == sentinel; }));
        uint64_t fingerprint = 0;
        CHECK(drr_ct_fingerprint(ctx, &fingerprint) == DRR_ERR_UNSUPPORTED);
        CHECK(drr_slab_load_begin(ctx, 0, blob.size()) == DRR_ERR_UNSUPPORTED);
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data(), 1) == DRR_ERR_UNSUPPORTED);
        CHECK(drr_slab_load_end(ctx, 0) == DRR_ERR_UNSUPPORTED);
        CHECK(drr_detach_slab(ctx, 0) == DRR_ERR_UNSUPPORTED);
        // The same scene without the light field still renders Siddon.
        CHECK(same_floats(plain.render(DRR_METHOD_SIDDON, identity), scene.render(DRR_METHOD_SIDDON, identity)));

        drr_config cfg = make_config(1, 1, 8, 8, DRR_FEATURE_SIDDON);
        cfg.slab_buffer_bytes = blob.size();
        CHECK(drr_context_size(&cfg) == 0);
        Blob memory(1 << 16);
        drr_context *none = nullptr;
        CHECK(drr_context_init(memory.data(), memory.size(), &cfg, &none) == DRR_ERR_ARGUMENT);
        CHECK(none == nullptr);
        cfg.features |= DRR_FEATURE_LIGHTFIELD;
        CHECK(drr_context_size(&cfg) > blob.size());
    }
    SUBCASE("slabs need a volume and the view") {
        drr_config cfg = make_config(1, 2, max_side, max_side, lightfield_features);
        ContextMemory fresh(cfg);
        drr_slab_info info;
        uint64_t fingerprint = 0;
        CHECK(drr_attach_slab(fresh.ctx, 0, blob.data(), blob.size()) == DRR_ERR_STATE);
        CHECK(drr_ct_fingerprint(fresh.ctx, &fingerprint) == DRR_ERR_STATE);
        CHECK(drr_slab_plan(fresh.ctx, 0, &search_space, focal_mm, image_mm, DRR_SLAB_F32, &info) == DRR_ERR_STATE);
        REQUIRE(drr_set_volume(fresh.ctx, &scene.volume, scene.setup.isocenter) == DRR_OK);
        CHECK(drr_attach_slab(fresh.ctx, 0, blob.data(), blob.size()) == DRR_ERR_STATE);
        CHECK(drr_slab_plan(fresh.ctx, 0, &search_space, focal_mm, image_mm, DRR_SLAB_F32, &info) == DRR_ERR_STATE);
        REQUIRE(drr_set_view(fresh.ctx, 1, &scene.view) == DRR_OK);
        CHECK(drr_attach_slab(fresh.ctx, 0, blob.data(), blob.size()) == DRR_ERR_STATE);
        CHECK(drr_attach_slab(fresh.ctx, 1, blob.data(), blob.size()) == DRR_OK);
    }
    SUBCASE("loading needs a slab buffer in the configuration") {
        CHECK(drr_slab_load_begin(scene.ctx(), 0, blob.size()) == DRR_ERR_UNSUPPORTED);
        CHECK(drr_slab_load_begin(scene.ctx(), 0, 1) == DRR_ERR_UNSUPPORTED);
    }
    SUBCASE("chunked loading: sizes and order") {
        Setup setup;
        setup.slab_buffer_bytes = blob.size();
        Scene loader(setup);
        drr_context *ctx = loader.ctx();
        const std::vector<float> borrowed = [&] {
            REQUIRE(drr_attach_slab(scene.ctx(), 0, blob.data(), blob.size()) == DRR_OK);
            return scene.render(DRR_METHOD_LIGHTFIELD, identity);
        }();

        CHECK(drr_slab_load_chunk(ctx, 0, blob.data(), 1) == DRR_ERR_STATE);
        CHECK(drr_slab_load_end(ctx, 0) == DRR_ERR_STATE);
        CHECK(drr_slab_load_begin(ctx, 0, blob.size() + 1) == DRR_ERR_CAPACITY);
        CHECK(drr_slab_load_begin(ctx, 0, 0) == DRR_ERR_ARGUMENT);
        CHECK(drr_slab_load_begin(ctx, 1, blob.size()) == DRR_ERR_CAPACITY);  // view index

        // A chunk past the announced size is refused and changes nothing: the load goes on.
        REQUIRE(drr_slab_load_begin(ctx, 0, blob.size()) == DRR_OK);
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data(), blob.size() - 10) == DRR_OK);
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data() + blob.size() - 10, 11) == DRR_ERR_CAPACITY);
        CHECK(drr_slab_load_chunk(ctx, 0, nullptr, 10) == DRR_ERR_ARGUMENT);
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data() + blob.size() - 10, 0) == DRR_OK);
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data() + blob.size() - 10, 10) == DRR_OK);
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data(), 1) == DRR_ERR_CAPACITY);
        REQUIRE(drr_slab_load_end(ctx, 0) == DRR_OK);
        CHECK(same_floats(loader.render(DRR_METHOD_LIGHTFIELD, identity), borrowed));
        // A begin refused for its size leaves the loaded slab attached.
        CHECK(drr_slab_load_begin(ctx, 0, blob.size() + 1) == DRR_ERR_CAPACITY);
        CHECK(same_floats(loader.render(DRR_METHOD_LIGHTFIELD, identity), borrowed));

        // A load that ends early leaves the view without a slab, and is over.
        REQUIRE(drr_slab_load_begin(ctx, 0, blob.size()) == DRR_OK);
        expect_render_refused(ctx, 0, DRR_METHOD_LIGHTFIELD, identity, pixels, DRR_ERR_STATE, "begin detaches");
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data(), blob.size() / 2) == DRR_OK);
        CHECK(drr_slab_load_end(ctx, 0) == DRR_ERR_TRUNCATED);
        expect_render_refused(ctx, 0, DRR_METHOD_LIGHTFIELD, identity, pixels, DRR_ERR_STATE, "truncated load");
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data(), 1) == DRR_ERR_STATE);
        CHECK(drr_slab_load_end(ctx, 0) == DRR_ERR_STATE);

        // A whole but corrupt slab fails at the end, with the status attach gives it.
        const Blob corrupt = with_byte_flipped(blob, blob.size() - 1);
        REQUIRE(drr_slab_load_begin(ctx, 0, corrupt.size()) == DRR_OK);
        CHECK(drr_slab_load_chunk(ctx, 0, corrupt.data(), corrupt.size()) == DRR_OK);
        CHECK(drr_slab_load_end(ctx, 0) == DRR_ERR_CHECKSUM);
        expect_render_refused(ctx, 0, DRR_METHOD_LIGHTFIELD, identity, pixels, DRR_ERR_STATE, "corrupt load");

        // Detach, of a borrowed slab and of a load under way.
        REQUIRE(drr_attach_slab(ctx, 0, blob.data(), blob.size()) == DRR_OK);
        CHECK(drr_detach_slab(ctx, 0) == DRR_OK);
        expect_render_refused(ctx, 0, DRR_METHOD_LIGHTFIELD, identity, pixels, DRR_ERR_STATE, "detached");
        CHECK(drr_detach_slab(ctx, 0) == DRR_OK);  // nothing attached: nothing to do
        REQUIRE(drr_slab_load_begin(ctx, 0, blob.size()) == DRR_OK);
        CHECK(drr_detach_slab(ctx, 0) == DRR_OK);
        CHECK(drr_slab_load_chunk(ctx, 0, blob.data(), 1) == DRR_ERR_STATE);
        CHECK(drr_detach_slab(ctx, 1) == DRR_ERR_CAPACITY);
        CHECK(drr_detach_slab(ctx, -1) == DRR_ERR_ARGUMENT);
    }
}

TEST_CASE("A slab loaded in chunks renders as the borrowed one, also from a bytewise copy of the context") {
    Scene scene;
    Slab slab = build_slab(scene);
    REQUIRE(drr_attach_slab(scene.ctx(), 0, slab.blob.data(), slab.blob.size()) == DRR_OK);
    std::vector<std::vector<float>> borrowed;
    borrowed.push_back(scene.render(DRR_METHOD_LIGHTFIELD, identity));
    for (const drr_pose &pose : inside_poses) borrowed.push_back(scene.render(DRR_METHOD_LIGHTFIELD, pose));
    const auto renders_as_borrowed = [&](drr_context *ctx) {
        std::vector<float> image(scene.pixels());
        REQUIRE(drr_render(ctx, 0, DRR_METHOD_LIGHTFIELD, &identity, image.data(), image.size()) == DRR_OK);
        CHECK(same_floats(image, borrowed[0]));
        for (std::size_t k = 0; k < std::size(inside_poses); ++k) {
            REQUIRE(drr_render(ctx, 0, DRR_METHOD_LIGHTFIELD, &inside_poses[k], image.data(), image.size()) == DRR_OK);
            CHECK(same_floats(image, borrowed[k + 1]));
        }
    };

    Setup setup;
    setup.slab_buffer_bytes = slab.blob.size();
    Scene loader(setup);
    // Odd sizes, so that chunks end anywhere: inside the header, across its end, inside values.
    const std::size_t sizes[] = {1, 7, 4093, 2, 1000, 65537, 3, 64};
    std::size_t done = 0;
    REQUIRE(drr_slab_load_begin(loader.ctx(), 0, slab.blob.size()) == DRR_OK);
    for (std::size_t k = 0; done < slab.blob.size(); ++k) {
        const std::size_t bytes = std::min(sizes[k % std::size(sizes)], slab.blob.size() - done);
        REQUIRE(drr_slab_load_chunk(loader.ctx(), 0, slab.blob.data() + done, bytes) == DRR_OK);
        done += bytes;
    }
    REQUIRE(drr_slab_load_end(loader.ctx(), 0) == DRR_OK);
    // The loaded slab is the context's copy: the caller's blob may go (once no view borrows it).
    REQUIRE(drr_detach_slab(scene.ctx(), 0) == DRR_OK);
    slab.blob = Blob(0);
    renders_as_borrowed(loader.ctx());

    // The loaded slab lives inside the context, by offset: a copy of the context's bytes renders
    // from its own copy of the slab, not from the original's.
    Blob copy(loader.mem.size);
    std::memcpy(copy.data(), loader.mem.bytes, loader.mem.size);
    std::memset(loader.mem.bytes, 0, loader.mem.size);
    drr_context *copied = reinterpret_cast<drr_context *>(copy.data());
    renders_as_borrowed(copied);

    // A loaded slab goes with its CT, as a borrowed one does.
    Setup other;
    other.other_ct = true;
    const std::vector<int16_t> other_voxels = phantom_of(other);
    const drr_volume other_ct = describe_volume(phantom_n, spacing_mm, DRR_VOXEL_I16_HU, other_voxels.data());
    REQUIRE(drr_set_volume(copied, &other_ct, scene.setup.isocenter) == DRR_OK);
    expect_render_refused(copied, 0, DRR_METHOD_LIGHTFIELD, identity, scene.pixels(), DRR_ERR_STATE,
                          "loaded slab of the old CT");
}

TEST_CASE("Coverage: a pose just inside the slab renders, just outside is out of range and writes nothing") {
    Scene scene;  // gantry 0: room x runs along the detector's u, and along the planes' u and s axes
    const Slab slab = build_slab(scene);
    const drr_slab_info &info = slab.info;
    REQUIRE(drr_attach_slab(scene.ctx(), 0, slab.blob.data(), slab.blob.size()) == DRR_OK);
    REQUIRE(scene.view.detector_u[0] == 1.0);
    const auto status_at = [&](double tx) {
        const drr_pose pose = {0, 0, 0, tx, 0, 0};
        std::vector<float> image(scene.pixels(), sentinel);
        const drr_status status = drr_render(scene.ctx(), 0, DRR_METHOD_LIGHTFIELD, &pose, image.data(), image.size());
        if (status != DRR_OK)
            CHECK(std::all_of(image.begin(), image.end(), [](float x) { return x == sentinel; }));
        return status;
    };

    for (double sign : {1.0, -1.0}) {
        CAPTURE(sign);
        // Moving the CT by tx along room x moves every ray, in the CT frame, by -tx along the planes'
        // u axis: the source's u is -tx and each pixel's s is its identity s minus tx. So the slab
        // covers tx up to the first of: pixel 0's s reaching s.first, u reaching u.first (and, for
        // negative tx, the last pixel's s reaching the last s, u reaching the last u).
        const double s_first_pixel = identity_pixel_on_image_plane(info, 0, 0)[0];
        const double s_last_pixel = identity_pixel_on_image_plane(info, scene.view.cols - 1, 0)[0];
        const double expected = sign > 0 ? std::min(s_first_pixel - info.s.first_mm, -info.u.first_mm)
                                         : std::max(s_last_pixel - last_mm(info.s), -last_mm(info.u));
        // The plan's margin: at least one sample of each plane beyond every pose searched.
        const double bound = sign > 0 ? search_space.hi[3] : search_space.lo[3];
        CHECK(sign * (expected - bound) >= std::min(image_mm, focal_mm) - 1e-9);

        // Bisection between the search bound (inside) and 200 mm away (outside).
        double in = bound, out = sign * 200.0;
        REQUIRE(status_at(in) == DRR_OK);
        REQUIRE(status_at(out) == DRR_ERR_RANGE);
        for (int step = 0; step < 80 && std::abs(out - in) > 1e-12; ++step) {
            const double mid = 0.5 * (in + out);
            (status_at(mid) == DRR_OK ? in : out) = mid;
        }
        CHECK(std::abs(in - expected) < 1e-9);
        CHECK(status_at(in - sign * 1e-6) == DRR_OK);
        CHECK(status_at(in + sign * 1e-6) == DRR_ERR_RANGE);
    }
    expect_render_refused(scene.ctx(), 0, DRR_METHOD_LIGHTFIELD, drr_pose{0, 0, 0, 200.0, 0, 0}, scene.pixels(),
                          DRR_ERR_RANGE, "200 mm off");
    expect_render_refused(scene.ctx(), 0, DRR_METHOD_LIGHTFIELD, drr_pose{0, 30.0, 0, 0, 0, 0}, scene.pixels(),
                          DRR_ERR_RANGE, "30 degrees off");
    // Out of range is the slab's limit, not the scene's: Siddon renders those poses.
    CHECK(largest(scene.render(DRR_METHOD_SIDDON, drr_pose{0, 30.0, 0, 0, 0, 0})) > 0.5);
}

TEST_CASE("A new CT, isocentre or view detaches the slabs made for the old one, and only those") {
    Setup setup;
    setup.max_views = 2;  // both views the same imager: one slab fits both
    Scene scene(setup);
    const Slab slab = build_slab(scene);
    const auto attach_both = [&] {
        for (int v = 0; v < 2; ++v)
            REQUIRE(drr_attach_slab(scene.ctx(), v, slab.blob.data(), slab.blob.size()) == DRR_OK);
    };
    attach_both();
    const drr_pose &pose = inside_poses[2];
    const std::vector<float> image = scene.render(DRR_METHOD_LIGHTFIELD, pose, 0);
    CHECK(same_floats(scene.render(DRR_METHOD_LIGHTFIELD, pose, 1), image));
    const auto detached = [&](int view, const char *what) {
        expect_render_refused(scene.ctx(), view, DRR_METHOD_LIGHTFIELD, pose, scene.pixels(), DRR_ERR_STATE, what);
    };

    // The same CT and view again keep their slabs; so does a refused call.
    REQUIRE(drr_set_volume(scene.ctx(), &scene.volume, scene.setup.isocenter) == DRR_OK);
    REQUIRE(drr_set_view(scene.ctx(), 0, &scene.view) == DRR_OK);
    const double bad_isocenter[3] = {0.0, std::nan(""), 0.0};
    CHECK(drr_set_volume(scene.ctx(), &scene.volume, bad_isocenter) == DRR_ERR_NOT_FINITE);
    drr_view bad_view = scene.view;
    bad_view.cols = max_side + 1;
    CHECK(drr_set_view(scene.ctx(), 1, &bad_view) == DRR_ERR_CAPACITY);
    for (int v = 0; v < 2; ++v) CHECK(same_floats(scene.render(DRR_METHOD_LIGHTFIELD, pose, v), image));

    // Another view on view 1: its slab goes, view 0's stays; going back does not bring it back.
    drr_view other_view;
    REQUIRE(drr_view_from_gantry(sad_mm, sid_mm, 10.0, detector_cols, detector_rows, pitch_mm, &other_view) == DRR_OK);
    REQUIRE(drr_set_view(scene.ctx(), 1, &other_view) == DRR_OK);
    detached(1, "view 1 changed");
    CHECK(same_floats(scene.render(DRR_METHOD_LIGHTFIELD, pose, 0), image));
    REQUIRE(drr_set_view(scene.ctx(), 1, &scene.view) == DRR_OK);
    detached(1, "view 1 changed back");
    attach_both();

    // Another CT (one voxel changed) detaches both; the first CT again does not re-attach.
    const std::vector<int16_t> other_voxels = phantom_of([] {
        Setup s;
        s.other_ct = true;
        return s;
    }());
    const drr_volume other_ct = describe_volume(phantom_n, spacing_mm, DRR_VOXEL_I16_HU, other_voxels.data());
    REQUIRE(drr_set_volume(scene.ctx(), &other_ct, scene.setup.isocenter) == DRR_OK);
    detached(0, "other CT");
    detached(1, "other CT");
    REQUIRE(drr_set_volume(scene.ctx(), &scene.volume, scene.setup.isocenter) == DRR_OK);
    detached(0, "first CT again");
    attach_both();

    // The same CT about another isocentre.
    const double other_isocenter[3] = {0.0, 0.0, 1.0};
    REQUIRE(drr_set_volume(scene.ctx(), &scene.volume, other_isocenter) == DRR_OK);
    detached(0, "other isocentre");
    detached(1, "other isocentre");
}

TEST_CASE("16-bit slabs: U16 and F16 render as their float32 slab, to their rounding") {
    Scene scene;
    const Slab f32 = build_slab(scene);
    const std::size_t count = slab_samples(f32.info);
    const float *samples = f32.samples();
    const float top = *std::max_element(samples, samples + count);
    REQUIRE(top > 0.0f);

    drr_slab_info u16_info = scene.plan(DRR_SLAB_U16);
    CHECK(u16_info.payload_bytes == count * sizeof(uint16_t));
    u16_info.scale = double(top) / 65535.0;
    std::vector<uint16_t> units(count);
    for (std::size_t k = 0; k < count; ++k) units[k] = uint16_t(std::lround(double(samples[k]) / u16_info.scale));
    const Slab u16 = make_slab(u16_info, units.data(), units.size() * sizeof(uint16_t));

    drr_slab_info f16_info = scene.plan(DRR_SLAB_F16);
    std::vector<uint16_t> halves(count);
    for (std::size_t k = 0; k < count; ++k) halves[k] = to_half(samples[k]);
    const Slab f16 = make_slab(f16_info, halves.data(), halves.size() * sizeof(uint16_t));

    // The slab's header keeps the scale and the value type.
    drr_slab_info read;
    REQUIRE(drr_slab_read_header(u16.blob.data(), u16.blob.size(), &read) == DRR_OK);
    check_same_info(read, u16.info);

    const auto render_with = [&](const Slab &slab, const drr_pose &pose) {
        REQUIRE(drr_attach_slab(scene.ctx(), 0, slab.blob.data(), slab.blob.size()) == DRR_OK);
        return scene.render(DRR_METHOD_LIGHTFIELD, pose);
    };
    // Interpolation weights sum to 1, so an image differs from the float32 one by at most the
    // samples' rounding: half a unit of scale for U16, 2^-11 relative (of at most `top`) for F16;
    // plus float rounding of the interpolation.
    const double slack = 1e-6 * double(top);
    std::vector<drr_pose> poses(std::begin(inside_poses), std::end(inside_poses));
    poses.push_back(identity);
    for (const drr_pose &pose : poses) {
        CAPTURE(pose.tx_mm);
        const std::vector<float> exact = render_with(f32, pose);
        const std::vector<float> units_image = render_with(u16, pose);
        const std::vector<float> half_image = render_with(f16, pose);
        for (std::size_t p = 0; p < exact.size(); ++p) {
            REQUIRE(std::abs(double(units_image[p]) - double(exact[p])) <= 0.5 * u16_info.scale + slack);
            REQUIRE(std::abs(double(half_image[p]) - double(exact[p])) <= std::ldexp(double(top), -11) + slack);
        }
    }
    // At the identity pose a U16 pixel is its sample's units times the scale, exactly.
    const std::vector<float> at_rest = render_with(u16, identity);
    const int iu = sample_at(u16.info.u, 0.0), iv = sample_at(u16.info.v, 0.0);
    const std::array<double, 2> anchor = identity_pixel_on_image_plane(u16.info, 0, 0);
    const int s0 = sample_at(u16.info.s, anchor[0]), t0 = sample_at(u16.info.t, anchor[1]);
    const std::size_t slice =
        (std::size_t(iu) * std::size_t(u16.info.v.count) + std::size_t(iv)) * slice_samples(u16.info);
    for (int b = 0; b < scene.view.rows; ++b)
        for (int a = 0; a < scene.view.cols; ++a) {
            const std::size_t k = slice + std::size_t(t0 + b) * std::size_t(u16.info.s.count) + std::size_t(s0 + a);
            REQUIRE(at_rest[std::size_t(b) * std::size_t(scene.view.cols) + std::size_t(a)] ==
                    float(units[k]) * float(u16_info.scale));
        }
}

TEST_CASE("Slice building: refusals leave the slice alone") {
    Scene scene;
    const drr_slab_info info = scene.plan();
    std::vector<float> slice(slice_samples(info), sentinel);
    const auto untouched = [&] {
        return std::all_of(slice.begin(), slice.end(), [](float x) { return x == sentinel; });
    };
    CHECK(drr_slab_render_slice(scene.ctx(), &info, info.u.count, 0, slice.data(), slice.size()) == DRR_ERR_ARGUMENT);
    CHECK(drr_slab_render_slice(scene.ctx(), &info, 0, -1, slice.data(), slice.size()) == DRR_ERR_ARGUMENT);
    CHECK(drr_slab_render_slice(scene.ctx(), &info, 0, 0, slice.data(), slice.size() - 1) == DRR_ERR_MEMORY);
    CHECK(drr_slab_render_slice(scene.ctx(), &info, 0, 0, nullptr, slice.size()) == DRR_ERR_ARGUMENT);
    Setup other;
    other.other_ct = true;
    Scene other_ct(other);
    CHECK(drr_slab_render_slice(other_ct.ctx(), &info, 0, 0, slice.data(), slice.size()) == DRR_ERR_MISMATCH);
    drr_slab_info bad = info;
    bad.payload_bytes += 4;
    CHECK(drr_slab_render_slice(scene.ctx(), &bad, 0, 0, slice.data(), slice.size()) == DRR_ERR_FORMAT);
    CHECK(untouched());
    CHECK(drr_slab_render_slice(scene.ctx(), &info, info.u.count - 1, info.v.count - 1, slice.data(), slice.size()) ==
          DRR_OK);
    CHECK_FALSE(untouched());
}

TEST_CASE("Slab planning: refusals leave the output alone") {
    Scene scene;
    drr_slab_info out;
    std::memset(&out, 0x5a, sizeof out);
    drr_slab_info before;
    std::memcpy(&before, &out, sizeof out);
    const auto plan = [&](const drr_search_space &search, double focal, double image, int32_t type, int view = 0) {
        return drr_slab_plan(scene.ctx(), view, &search, focal, image, type, &out);
    };
    drr_search_space reversed = search_space;
    std::swap(reversed.lo[4], reversed.hi[4]);
    CHECK(plan(reversed, focal_mm, image_mm, DRR_SLAB_F32) == DRR_ERR_ARGUMENT);
    CHECK(plan(search_space, 0.0, image_mm, DRR_SLAB_F32) == DRR_ERR_ARGUMENT);
    CHECK(plan(search_space, focal_mm, -image_mm, DRR_SLAB_F32) == DRR_ERR_ARGUMENT);
    CHECK(plan(search_space, focal_mm, 1e-6, DRR_SLAB_F32) == DRR_ERR_ARGUMENT);  // too many samples
    CHECK(plan(search_space, focal_mm, image_mm, 0) == DRR_ERR_ARGUMENT);
    CHECK(plan(search_space, focal_mm, image_mm, DRR_SLAB_U16 + 1) == DRR_ERR_ARGUMENT);
    CHECK(plan(search_space, focal_mm, image_mm, DRR_SLAB_F32, 1) == DRR_ERR_CAPACITY);
    CHECK(plan(search_space, focal_mm, image_mm, DRR_SLAB_F32, -1) == DRR_ERR_ARGUMENT);
    // Moving the CT 290 mm towards a source 300 mm from the isocentre puts it past the source.
    drr_search_space towards_source = search_space;
    towards_source.hi[5] = sad_mm - 10.0;
    CHECK(plan(towards_source, focal_mm, image_mm, DRR_SLAB_F32) == DRR_ERR_GEOMETRY);
    CHECK(std::memcmp(&out, &before, sizeof out) == 0);
    CHECK(drr_slab_plan(scene.ctx(), 0, nullptr, focal_mm, image_mm, DRR_SLAB_F32, &out) == DRR_ERR_ARGUMENT);
    CHECK(drr_slab_plan(scene.ctx(), 0, &search_space, focal_mm, image_mm, DRR_SLAB_F32, nullptr) == DRR_ERR_ARGUMENT);

    uint64_t sum = 0;
    CHECK(drr_slab_checksum(nullptr, 0, &sum) == DRR_OK);
    CHECK(drr_slab_checksum(nullptr, 1, &sum) == DRR_ERR_ARGUMENT);
    CHECK(drr_slab_checksum(&out, sizeof out, nullptr) == DRR_ERR_ARGUMENT);
}

// The header-size field (bytes 12..15) is checked after the header checksum, so a corrupt
// byte there reads as corrupt, as anywhere else in the header (it once read as "not a slab").
TEST_CASE("A corrupt byte in the header-size field is a checksum error, as in the rest of the header") {
    Scene scene;
    const Slab slab = build_slab(scene);
    for (std::size_t at = 12; at < 16; ++at) {
        CAPTURE(at);
        const Blob bad = with_byte_flipped(slab.blob, at);
        drr_slab_info info;
        CHECK(drr_slab_read_header(bad.data(), bad.size(), &info) == DRR_ERR_CHECKSUM);
        CHECK(drr_attach_slab(scene.ctx(), 0, bad.data(), bad.size()) == DRR_ERR_CHECKSUM);
    }
}
