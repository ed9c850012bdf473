// SPDX-License-Identifier: Apache-2.0
// Fuzz target: the slab validator. A context with a small CT and view holds one real slab built
// once; each input either is a blob of its own (raw bytes), or corrupts that real slab: bytes of
// its payload, with the checksums made right again (so that what lies past them, the samples'
// own check, is reached), or fields of its header info, written back through
// drr_slab_write_header(). Each blob goes to drr_slab_read_header(), drr_attach_slab() and the
// chunked load; a refused call must leave the context bytes untouched, an accepted slab must
// render finite, non-negative light-field DRRs and detach.
#include <cmath>
#include <cstdint>
#include <vector>

#include "fuzz_support.hpp"

using drr::fuzz::expect;

namespace {

constexpr int n = 8, cols = 12, rows = 10;

// A copy of a blob at DRR_SLAB_ALIGNMENT, as borrowed slabs must be (an unaligned one is
// refused, tested elsewhere).
struct AlignedBlob {
    std::vector<unsigned char> storage;
    unsigned char *data = nullptr;
    std::size_t size = 0;
    explicit AlignedBlob(const std::vector<unsigned char> &blob)
        : storage(blob.size() + DRR_SLAB_ALIGNMENT), size(blob.size()) {
        data = drr::fuzz::aligned_start(storage, DRR_SLAB_ALIGNMENT);
        if (size > 0) std::memcpy(data, blob.data(), size);
    }
};

struct World {
    drr::fuzz::ContextMemory mem;
    std::vector<int16_t> voxels;
    std::vector<unsigned char> slab;  // header and payload of the real slab, u16
    drr_slab_info info;
};

World &world() {
    static World w = [] {
        World w;
        drr_config cfg = drr::test::make_config(1, 1, cols, rows, DRR_FEATURE_SIDDON | DRR_FEATURE_LIGHTFIELD);
        cfg.slab_buffer_bytes = 1 << 16;  // the real slab is a few KiB; a small context keeps snapshots cheap
        expect(w.mem.init(cfg), "context");
        w.voxels.assign(n * n * n, 0);
        for (int i = 0; i < n * n * n; ++i) w.voxels[std::size_t(i)] = int16_t((i * 37) % 200);
        drr_volume volume;
        std::memset(&volume, 0, sizeof volume);
        volume.struct_size = sizeof volume;
        for (int a = 0; a < 3; ++a) {
            volume.dims[a] = n;
            volume.spacing_mm[a] = 4.0;
            volume.origin_mm[a] = -14.0;
        }
        volume.voxel_type = DRR_VOXEL_I16_HU;
        volume.voxels = w.voxels.data();
        const double iso[3] = {0, 0, 0};
        expect(drr_set_volume(w.mem.ctx, &volume, iso) == DRR_OK, "volume");
        drr_view view;
        expect(drr_view_from_gantry(300.0, 450.0, 30.0, cols, rows, 6.0, &view) == DRR_OK, "view");
        expect(drr_set_view(w.mem.ctx, 0, &view) == DRR_OK, "set view");
        const drr_search_space search = {{-1, -1, -1, -2, -2, -2}, {1, 1, 1, 2, 2, 2}};
        expect(drr_slab_plan(w.mem.ctx, 0, &search, 30.0, 6.0, DRR_SLAB_U16, &w.info) == DRR_OK, "plan");
        const std::size_t slice = std::size_t(w.info.s.count) * std::size_t(w.info.t.count);
        std::vector<float> samples(slice * std::size_t(w.info.u.count) * std::size_t(w.info.v.count));
        float largest = 0.0f;
        for (int iu = 0; iu < w.info.u.count; ++iu)
            for (int iv = 0; iv < w.info.v.count; ++iv) {
                float *at = samples.data() + (std::size_t(iu) * w.info.v.count + iv) * slice;
                expect(drr_slab_render_slice(w.mem.ctx, &w.info, iu, iv, at, slice) == DRR_OK, "slice");
            }
        for (float x : samples) largest = std::fmax(largest, x);
        w.info.scale = largest > 0.0f ? double(largest) / 65535.0 : 1.0;
        w.slab.assign(DRR_SLAB_HEADER_BYTES + w.info.payload_bytes, 0);
        expect(drr_slab_encode_values(samples.data(), samples.size(), DRR_SLAB_U16, w.info.scale,
                                      w.slab.data() + DRR_SLAB_HEADER_BYTES) == DRR_OK,
               "encode");
        expect(drr_slab_checksum(w.slab.data() + DRR_SLAB_HEADER_BYTES, w.info.payload_bytes,
                                 &w.info.payload_checksum) == DRR_OK,
               "checksum");
        expect(drr_slab_write_header(&w.info, w.slab.data(), DRR_SLAB_HEADER_BYTES) == DRR_OK, "header");
        expect(w.slab.size() <= cfg.slab_buffer_bytes, "the real slab fits the buffer");
        const AlignedBlob real(w.slab);
        expect(drr_attach_slab(w.mem.ctx, 0, real.data, real.size) == DRR_OK, "the real slab attaches");
        expect(drr_detach_slab(w.mem.ctx, 0) == DRR_OK, "detach");
        return w;
    }();
    return w;
}

// Refused: nothing changed. Accepted: it renders sane images and detaches.
void try_blob(World &w, const unsigned char *blob, std::size_t bytes, std::size_t chunk) {
    drr_slab_info info;
    if (drr_slab_read_header(blob, bytes, &info) == DRR_OK)
        expect(info.payload_bytes <= bytes, "a header read from fewer bytes than its payload");
    std::vector<unsigned char> before = w.mem.snapshot();
    drr_status attached = drr_attach_slab(w.mem.ctx, 0, blob, bytes);
    if (attached != DRR_OK) expect(w.mem.same_as(before), "a refused attach changed the context");
    if (attached == DRR_OK) drr::fuzz::count_accepted("slab attach");
    if (attached != DRR_OK) {
        // The same bytes through the chunked load: refused at begin, a chunk or the end.
        drr_status status = drr_slab_load_begin(w.mem.ctx, 0, bytes);
        if (status != DRR_OK) expect(w.mem.same_as(before), "a refused load_begin changed the context");
        for (std::size_t at = 0; status == DRR_OK && at < bytes; at += chunk) {
            const std::vector<unsigned char> mid = w.mem.snapshot();
            status = drr_slab_load_chunk(w.mem.ctx, 0, blob + at, bytes - at < chunk ? bytes - at : chunk);
            if (status != DRR_OK) expect(w.mem.same_as(mid), "a refused chunk changed the context");
        }
        if (status == DRR_OK) {
            const std::vector<unsigned char> mid = w.mem.snapshot();
            status = drr_slab_load_end(w.mem.ctx, 0);
            if (status != DRR_OK) expect(w.mem.same_as(mid), "a refused load_end changed the context");
            if (status == DRR_OK) drr::fuzz::count_accepted("slab chunked load");
        }
        attached = status;
    }
    if (attached == DRR_OK) {
        const drr_pose poses[2] = {{0, 0, 0, 0, 0, 0}, {0.7, -0.4, 0.9, 1.5, -1.0, 0.5}};
        std::vector<float> image(std::size_t(cols) * rows);
        for (const drr_pose &pose : poses)
            if (drr_render(w.mem.ctx, 0, DRR_METHOD_LIGHTFIELD, &pose, image.data(), image.size()) == DRR_OK)
                for (float x : image) expect(std::isfinite(x) && x >= 0.0f, "an attached slab rendered a bad pixel");
    }
    // Back to no slab, also after a load left open.
    const drr_status detached = drr_detach_slab(w.mem.ctx, 0);
    expect(detached == DRR_OK, "detach");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
    World &w = world();
    drr::fuzz::Input in(data, size);
    const uint8_t mode = in.take<uint8_t>();
    const std::size_t chunk = 256 + in.take<uint16_t>() % 4096;
    std::vector<unsigned char> blob;
    switch (mode % 3) {
        case 0:  // raw bytes
            blob.assign(in.rest(), in.rest() + in.rest_size());
            break;
        case 1: {  // the real slab with payload bytes changed, checksums made right
            blob = w.slab;
            const std::size_t payload = blob.size() - DRR_SLAB_HEADER_BYTES;
            while (in.rest_size() >= 3) {
                const std::size_t at = in.take<uint16_t>() % payload;
                blob[DRR_SLAB_HEADER_BYTES + at] ^= in.take<uint8_t>();
            }
            drr_slab_info info = w.info;
            expect(drr_slab_checksum(blob.data() + DRR_SLAB_HEADER_BYTES, payload, &info.payload_checksum) == DRR_OK &&
                       drr_slab_write_header(&info, blob.data(), DRR_SLAB_HEADER_BYTES) == DRR_OK,
                   "the real header with a new payload checksum is consistent");
            break;
        }
        default: {  // the real slab's header info with bytes changed, written back if it is consistent
            blob = w.slab;
            drr_slab_info info = w.info;
            unsigned char *fields = reinterpret_cast<unsigned char *>(&info);
            while (in.rest_size() >= 3) {
                const std::size_t at = in.take<uint16_t>() % sizeof info;
                fields[at] ^= in.take<uint8_t>();
            }
            if (drr_slab_write_header(&info, blob.data(), DRR_SLAB_HEADER_BYTES) != DRR_OK) return 0;
            if (mode & 4)
                blob.resize(DRR_SLAB_HEADER_BYTES + (info.payload_bytes < (1u << 20) ? info.payload_bytes : 0));
            break;
        }
    }
    const AlignedBlob aligned(blob);
    try_blob(w, aligned.data, aligned.size, chunk);
    return 0;
}
