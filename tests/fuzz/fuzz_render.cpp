// Fuzz target: the C API's argument checking on the render path, with every field of every
// struct taken raw from the input (NaN, infinities, huge and negative values, unknown codes):
// configuration, volume, isocentre, views (raw and from the gantry shorthand), pose, method and
// image length. Every call must return a status; a refused call must leave the context bytes and
// the image untouched; an accepted render must give finite, non-negative line integrals.
#include <cmath>
#include <cstdint>
#include <vector>

#include "fuzz_support.hpp"

using drr::fuzz::expect;

namespace {

constexpr float sentinel = -12345.0f;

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

    for (int v = 0; v < 2; ++v) {
        drr_view view;
        if (in.take<uint8_t>() & 1) {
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
        checked(mem, [&] { return drr_set_view(mem.ctx, index, &view); });
    }

    for (int r = 0; r < 3 && in.rest_size() > 0; ++r) {
        drr_pose pose;
        double *p = &pose.rx_deg;
        for (int k = 0; k < 6; ++k) p[k] = in.take<double>();
        const int32_t view = in.take<int8_t>() % 3, method = in.take<uint8_t>() % 5;
        const std::size_t len = in.take<uint16_t>() % 300;
        std::vector<float> image(len + 1, sentinel);  // one more: nothing written past len
        const bool rendered = checked(mem, [&] { return drr_render(mem.ctx, view, method, &pose, image.data(), len); });
        if (rendered) {
            for (std::size_t i = 0; i < len; ++i)
                if (image[i] != sentinel) expect(std::isfinite(image[i]) && image[i] >= 0.0f, "a bad pixel");
        } else {
            for (std::size_t i = 0; i < len; ++i) expect(image[i] == sentinel, "a refused render wrote the image");
        }
        expect(image[len] == sentinel, "a render wrote past image_len");
    }
    return 0;
}
