// SPDX-License-Identifier: Apache-2.0
// Fuzz target: the C API's argument checking on the render path, with every field of every
// struct taken raw from the input (NaN, infinities, huge and negative values, unknown codes):
// configuration, volume, isocentre, views (raw and from the gantry shorthand), pose, method and
// image length. Every call must return a status; a refused call must leave the context bytes and
// the image untouched; an accepted render must write every one of the view's cols x rows pixels,
// each a finite, non-negative line integral, and nothing after them.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "fuzz_support.hpp"

using drr::fuzz::expect;

namespace {

// What the image holds before a render: a quiet NaN with a payload of its own, compared bytewise.
// No accepted pixel can be a NaN, and no NaN a bug might write has these bits by chance.
constexpr uint32_t sentinel_bits = 0x7fedcba9u;
void fill_sentinel(float *at) { std::memcpy(at, &sentinel_bits, sizeof *at); }
bool is_sentinel(const float *at) { return std::memcmp(at, &sentinel_bits, sizeof *at) == 0; }

// A view this input set: how (raw or through the gantry shorthand) and its size.
struct SetView {
    const char *setup = nullptr;  // nullptr: not set
    int32_t cols = 0, rows = 0;
};

const char *method_name(int32_t method) {
    switch (method) {
        case DRR_METHOD_SIDDON: return "siddon";
        case DRR_METHOD_TRILINEAR: return "trilinear";
        case DRR_METHOD_LIGHTFIELD: return "lightfield";
        default: return "unknown method";
    }
}

// A refused call changes nothing; returns whether it was accepted.
template <typename Call>
bool checked(drr::fuzz::ContextMemory &mem, Call call) {
    const std::vector<unsigned char> before = mem.snapshot();
    const drr_status status = call();
    if (status != DRR_OK) expect(mem.same_as(before), "a refused call changed the context");
    return status == DRR_OK;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
    drr::fuzz::Input in(data, size);
    // A small configuration (the sizes themselves are checked by drr_context_size's own tests).
    // Every value is read into a local of its own, in the order written: the arguments of one call
    // are evaluated in an unspecified order (clang left to right, g++ right to left), which would
    // give the same input another meaning under each compiler. This order is clang's, the one the
    // corpus was found with.
    const uint8_t shape = in.take<uint8_t>();
    const uint8_t max_cols = in.take<uint8_t>();
    const uint8_t max_rows = in.take<uint8_t>();
    const uint8_t features = in.take<uint8_t>();
    drr_config cfg = drr::test::make_config(1 + (shape & 1), 1 + ((shape >> 1) & 1), 1 + max_cols % 16,
                                            1 + max_rows % 16, features & 0x0f);
    if (shape & 0x80) cfg.trilinear_step_mm = in.take<double>();
    static drr::fuzz::ContextMemory mem;
    if (!mem.init(cfg)) return 0;

    drr_volume volume;
    std::memset(&volume, 0, sizeof volume);
    volume.struct_size = sizeof volume;
    for (int a = 0; a < 3; ++a) volume.dims[a] = 1 + in.take<uint8_t>() % 6;
    if (shape & 0x40) {
        // The extent first, then the axis: the order C++17 gave the assignment this was
        // (dims[take()] = take(): the right side is sequenced first, by both compilers).
        const int32_t extent = in.take<int32_t>();
        const uint8_t axis = in.take<uint8_t>();
        volume.dims[axis % 3] = extent;
    }
    for (int a = 0; a < 3; ++a) volume.spacing_mm[a] = in.take<double>();
    for (int a = 0; a < 3; ++a) volume.origin_mm[a] = in.take<double>();
    volume.voxel_type = in.take<uint8_t>() % 4;
    volume.mu_water_per_mm = in.take<double>();
    volume.air_threshold_hu = in.take<double>();
    const std::size_t voxels = std::size_t(volume.dims[0] > 0 && volume.dims[0] <= 6 ? volume.dims[0] : 1) *
                               std::size_t(volume.dims[1] > 0 && volume.dims[1] <= 6 ? volume.dims[1] : 1) *
                               std::size_t(volume.dims[2] > 0 && volume.dims[2] <= 6 ? volume.dims[2] : 1);
    // The voxels come from the input, 4 bytes each (room for either type). The library reads as
    // many as the dims say, which the caller vouches for: dims beyond 6, with no memory behind them
    // here, are made 0 instead, so the call is still made and must be refused.
    std::vector<float> storage(voxels);
    for (float &x : storage) x = in.take<float>();
    if (volume.dims[0] > 6 || volume.dims[1] > 6 || volume.dims[2] > 6) volume.dims[0] = 0;
    volume.voxels = storage.data();
    double isocenter[3];
    for (double &x : isocenter) x = in.take<double>();
    checked(mem, [&] { return drr_set_volume(mem.ctx, &volume, isocenter); });

    SetView views[3];  // the indices a set_view can be accepted at (max_views is at most 2)
    for (int v = 0; v < 2; ++v) {
        drr_view view;
        const bool gantry_view = in.take<uint8_t>() & 1;
        if (gantry_view) {
            const double sad = in.take<double>(), sid = in.take<double>(), gantry = in.take<double>(),
                         pitch = in.take<double>();
            const int32_t cols = in.take<int8_t>(), rows = in.take<int8_t>();
            if (drr_view_from_gantry(sad, sid, gantry, cols, rows, pitch, &view) != DRR_OK) continue;
        } else {
            double *fields[] = {view.source_mm, view.detector_center_mm, view.detector_u, view.detector_v};
            for (double *f : fields)
                for (int i = 0; i < 3; ++i) f[i] = in.take<double>();
            view.pixel_mm[0] = in.take<double>();
            view.pixel_mm[1] = in.take<double>();
            view.cols = in.take<int8_t>();
            view.rows = in.take<int8_t>();
        }
        const int32_t index = in.take<int8_t>() % 3;
        if (checked(mem, [&] { return drr_set_view(mem.ctx, index, &view); })) {
            expect(index >= 0 && index < 3, "a view accepted at an index beyond max_views");
            views[index] = {gantry_view ? "gantry" : "raw", view.cols, view.rows};
        }
    }

    for (int r = 0; r < 3 && in.rest_size() > 0; ++r) {
        drr_pose pose;
        double *p = &pose.rx_deg;
        for (int k = 0; k < 6; ++k) p[k] = in.take<double>();
        const int32_t view = in.take<int8_t>() % 3, method = in.take<uint8_t>() % 5;
        const std::size_t len = in.take<uint16_t>() % 300;
        std::vector<float> image(len + 1);  // one more: nothing written past len
        for (float &x : image) fill_sentinel(&x);
        const bool rendered = checked(mem, [&] { return drr_render(mem.ctx, view, method, &pose, image.data(), len); });
        std::size_t written = 0;  // the pixels that must have been written: the view's, all of them
        if (rendered) {
            expect(view >= 0 && view < 3 && views[view].setup != nullptr, "a render of a view never set");
            const SetView &set = views[view];
            written = std::size_t(set.cols) * std::size_t(set.rows);
            expect(written <= len, "a render into an image smaller than the view");
            for (std::size_t i = 0; i < written; ++i) {
                expect(!is_sentinel(&image[i]), "an accepted render left a pixel of the view unwritten");
                expect(std::isfinite(image[i]) && image[i] >= 0.0f, "a bad pixel");
            }
            drr::fuzz::count_accepted(std::string("render ") + method_name(method) + " " + set.setup);
        }
        for (std::size_t i = written; i <= len; ++i)
            expect(is_sentinel(&image[i]),
                   rendered ? "a render wrote past the view's pixels" : "a refused render wrote the image");
    }
    return 0;
}
