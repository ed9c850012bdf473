// SPDX-License-Identifier: Apache-2.0
// The light-field calls of a context: planning and building slabs, attaching them (borrowed or
// loaded in chunks into the view's buffer) and checking that a slab was made for this scene.
#include <cmath>
#include <cstring>

#include "drr/common/context.hpp"
#include "drr/common/render.hpp"
#include "drr/lightfield/checksum.hpp"

namespace drr {
namespace {

// How close a slab's recorded scene must be to the context's: positions and lengths in mm,
// unit vectors. Far below any clinical tolerance, far above rounding differences between the
// host that built the slab and the controller (a view the caller computed with a sin and cos of
// its own, or a slab built before the library had its own, trig.hpp).
constexpr double same_mm = 1e-6;
constexpr double same_direction = 1e-9;

bool close(const double *a, const double *b, int n, double tolerance) {
    for (int i = 0; i < n; ++i)
        if (!(std::abs(a[i] - b[i]) <= tolerance)) return false;
    return true;
}

bool close(const Vec3 &a, const Vec3 &b, double tolerance) { return (a - b).lpNorm<Eigen::Infinity>() <= tolerance; }

bool same_view(const ViewDesc &a, const ViewDesc &b) {
    return close(a.source_mm, b.source_mm, 3, same_mm) &&
           close(a.detector_center_mm, b.detector_center_mm, 3, same_mm) &&
           close(a.detector_u, b.detector_u, 3, same_direction) &&
           close(a.detector_v, b.detector_v, 3, same_direction) && close(a.pixel_mm, b.pixel_mm, 2, same_mm) &&
           a.cols == b.cols && a.rows == b.rows;
}

}  // namespace

Status Context::check_slab_call(int view) const {
    if (!has_lightfield()) return Status::unsupported;
    if (view < 0) return Status::argument;
    if (view >= config_.max_views) return Status::capacity;
    if (!has_volume_ || !view_is_set(view)) return Status::state;
    return Status::ok;
}

Status Context::ct_fingerprint(std::uint64_t *out) const {
    if (out == nullptr) return Status::argument;
    if (!has_lightfield()) return Status::unsupported;
    if (!has_volume_) return Status::state;
    *out = ct_fingerprint_;
    return Status::ok;
}

Status Context::plan_slab(int view, const SearchSpace &search, const SlabSampling &sampling, SlabValueType type,
                          SlabHeader *out) const {
    if (out == nullptr) return Status::argument;
    Status status = check_slab_call(view);
    if (status != Status::ok) return status;
    if (type != SlabValueType::f32 && type != SlabValueType::f16 && type != SlabValueType::u16) return Status::argument;
    double low[3], high[3];
    box_in_ct(grid_, tissue_.empty() ? grid_.whole() : tissue_, low, high);
    SlabHeader h;
    status = plan_slab_geometry(views()[view], isocenter(), search, sampling, vec(low), vec(high), &h.geometry);
    if (status != Status::ok) return status;
    h.type = type;
    h.search = search;
    h.sampling = sampling;
    h.view = views()[view];
    for (int a = 0; a < 3; ++a) h.isocenter_ct[a] = isocenter_ct_mm_[a];
    h.ct_fingerprint = ct_fingerprint_;
    h.payload_bytes = slab_payload_bytes(h);
    *out = h;
    return Status::ok;
}

Status Context::render_slab_slice(const SlabHeader &header, int iu, int iv, float *slice, std::size_t slice_len) {
    if (slice == nullptr) return Status::argument;
    if (!has_lightfield() || (config_.features & feature_siddon) == 0) return Status::unsupported;
    if (!has_volume_) return Status::state;
    Status status = check_slab_header(header);
    if (status != Status::ok) return status;
    if (header.ct_fingerprint != ct_fingerprint_ || !close(header.isocenter_ct, isocenter_ct_mm_, 3, same_mm))
        return Status::mismatch;
    const SlabGeometry &g = header.geometry;
    if (iu < 0 || iu >= g.u.count || iv < 0 || iv >= g.v.count) return Status::argument;
    if (std::uint64_t(slice_len) < std::uint64_t(g.s.count) * std::uint64_t(g.t.count)) return Status::memory;
    double low[3], high[3];
    box_in_ct(grid_, tissue_.empty() ? grid_.whole() : tissue_, low, high);
    RenderJob job;
    const VoxelGrid grid = render_grid();
    job.grid = &grid;
    job.clip = tissue_;
    job.method = Method::siddon;
    job.fan = slab_slice_fan(g, iu, iv, slab_far_depth(g, vec(low), vec(high)));
    render_image(job, config_.threads, slice);
    return Status::ok;
}

Status Context::check_slab_made_for(int view, const SlabHeader &h) const {
    if (h.ct_fingerprint != ct_fingerprint_) return Status::mismatch;
    if (!close(h.isocenter_ct, isocenter_ct_mm_, 3, same_mm)) return Status::mismatch;
    if (!same_view(h.view, views()[view])) return Status::mismatch;
    // The planes must be this view's: the header's geometry is what rendering trusts.
    SlabGeometry frame;
    slab_frame(views()[view], isocenter(), &frame);
    const SlabGeometry &g = h.geometry;
    if (!close(g.normal, frame.normal, same_direction) || !close(g.axis_u, frame.axis_u, same_direction) ||
        !close(g.axis_v, frame.axis_v, same_direction) || !close(g.focal_origin, frame.focal_origin, same_mm) ||
        !close(g.image_origin, frame.image_origin, same_mm))
        return Status::mismatch;
    return Status::ok;
}

Status Context::check_slab_blob(int view, const unsigned char *blob, std::size_t bytes, SlabHeader *out) const {
    SlabHeader h;
    Status status = read_slab_header(blob, bytes, &h);
    if (status != Status::ok) return status;
    if (h.shard_count != 1) return Status::format;
    // Exactly header + payload: shorter is cut off, longer is not a slab (two back to back, say).
    const std::uint64_t after_header = std::uint64_t(bytes - slab_header_bytes);
    if (h.payload_bytes > after_header) return Status::truncated;
    if (h.payload_bytes < after_header) return Status::format;
    if (checksum64(blob + slab_header_bytes, std::size_t(h.payload_bytes)) != h.payload_checksum)
        return Status::checksum;
    // Line integrals are finite and >= 0: a sick builder's NaN would spread over whole pixels.
    if (!slab_values_valid(h.type, blob + slab_header_bytes, std::size_t(h.payload_bytes) / slab_value_bytes(h.type)))
        return Status::format;
    status = check_slab_made_for(view, h);
    if (status != Status::ok) return status;
    *out = h;
    return Status::ok;
}

Status Context::attach_slab(int view, const void *blob, std::size_t bytes) {
    Status status = check_slab_call(view);
    if (status != Status::ok) return status;
    if (blob == nullptr) return Status::argument;
    if (reinterpret_cast<std::uintptr_t>(blob) % slab_alignment != 0) return Status::alignment;
    SlabHeader h;
    status = check_slab_blob(view, static_cast<const unsigned char *>(blob), bytes, &h);
    if (status != Status::ok) return status;
    SlabSlot &slot = slabs()[view];
    slot = SlabSlot{};
    slot.state = SlabSlot::State::attached;
    slot.borrowed = static_cast<const unsigned char *>(blob);
    slot.header = h;
    return Status::ok;
}

Status Context::load_slab_begin(int view, std::size_t bytes) {
    Status status = check_slab_call(view);
    if (status != Status::ok) return status;
    if (config_.slab_buffer_bytes == 0) return Status::unsupported;
    if (bytes == 0) return Status::argument;
    if (std::uint64_t(bytes) > config_.slab_buffer_bytes) return Status::capacity;
    SlabSlot &slot = slabs()[view];
    slot = SlabSlot{};
    slot.state = SlabSlot::State::loading;
    slot.expected = bytes;
    return Status::ok;
}

Status Context::load_slab_chunk(int view, const void *chunk, std::size_t bytes) {
    if (!has_lightfield()) return Status::unsupported;
    if (view < 0) return Status::argument;
    if (view >= config_.max_views) return Status::capacity;
    SlabSlot &slot = slabs()[view];
    if (slot.state != SlabSlot::State::loading) return Status::state;
    if (chunk == nullptr && bytes != 0) return Status::argument;
    if (std::uint64_t(bytes) > slot.expected - slot.received) return Status::capacity;
    if (bytes != 0) std::memcpy(slab_buffer(view) + slot.received, chunk, bytes);
    slot.received += bytes;
    return Status::ok;
}

Status Context::load_slab_end(int view) {
    if (!has_lightfield()) return Status::unsupported;
    if (view < 0) return Status::argument;
    if (view >= config_.max_views) return Status::capacity;
    SlabSlot &slot = slabs()[view];
    if (slot.state != SlabSlot::State::loading) return Status::state;
    Status status = check_slab_call(view);
    if (status == Status::ok && slot.received < slot.expected) status = Status::truncated;
    SlabHeader h;
    if (status == Status::ok) status = check_slab_blob(view, slab_buffer(view), std::size_t(slot.received), &h);
    // On failure the load stays as it was (begin again, or detach): a failing call changes nothing.
    if (status != Status::ok) return status;
    slot = SlabSlot{};
    slot.state = SlabSlot::State::attached;
    slot.in_buffer = true;
    slot.header = h;
    return Status::ok;
}

Status Context::detach_slab(int view) {
    if (!has_lightfield()) return Status::unsupported;
    if (view < 0) return Status::argument;
    if (view >= config_.max_views) return Status::capacity;
    slabs()[view] = SlabSlot{};
    return Status::ok;
}

Status Context::plan_lightfield(int view, const RayFan &fan, Slab *slab, LightfieldImage *image) {
    const SlabSlot &slot = slabs()[view];
    if (slot.state != SlabSlot::State::attached) return Status::state;
    const unsigned char *blob = slot.in_buffer ? slab_buffer(view) : slot.borrowed;
    slab->geometry = slot.header.geometry;
    slab->type = slot.header.type;
    slab->scale = slot.header.scale;
    slab->samples = blob + slab_header_bytes;
    // A slab sample is a whole-line integral: it is this pose's DRR only while the tissue lies
    // between source and detector (as planning required for the search space).
    double low[3], high[3];
    box_in_ct(grid_, tissue_.empty() ? grid_.whole() : tissue_, low, high);
    if (!box_between_source_and_detector(fan, vec(low), vec(high))) return Status::range;
    return plan_lightfield_image(*slab, fan, image);
}

void Context::detach_stale_slabs() {
    if (!has_lightfield()) return;
    for (int view = 0; view < config_.max_views; ++view) {
        SlabSlot &slot = slabs()[view];
        if (slot.state == SlabSlot::State::empty) continue;
        if (!has_volume_ || !view_is_set(view) ||
            (slot.state == SlabSlot::State::attached && check_slab_made_for(view, slot.header) != Status::ok))
            slot = SlabSlot{};
    }
}

}  // namespace drr
