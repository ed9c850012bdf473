// SPDX-License-Identifier: Apache-2.0
#include "bench/plastimatch_moved.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "common/pose_error.hpp"
#include "io/metaimage.hpp"

namespace drr::bench {

namespace {

using ct::Matrix3;

Point3 transposed_times(const Matrix3 &m, const Point3 &x) {
    return {m[0] * x[0] + m[3] * x[1] + m[6] * x[2], m[1] * x[0] + m[4] * x[1] + m[7] * x[2],
            m[2] * x[0] + m[5] * x[1] + m[8] * x[2]};
}
Matrix3 transposed(const Matrix3 &m) { return {m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8]}; }
double distance(const Point3 &a, const Point3 &b) {
    return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}
Point3 point(const double x[3]) { return {x[0], x[1], x[2]}; }
void store(const Point3 &p, double out[3]) { std::copy(p.begin(), p.end(), out); }

// mu per mm of every int16 HU value, as the firmware evaluates it (drr.h: DRR_VOXEL_I16_HU and
// drr_volume.calibration).
std::vector<float> mu_of_hu(const drr_volume &v) {
    const double mu_water = v.mu_water_per_mm > 0 ? v.mu_water_per_mm : 0.02;
    std::vector<float> mu(65536);
    for (int hu = -32768; hu <= 32767; ++hu) {
        double m = mu_water * std::max(0.0, 1.0 + hu / 1000.0);
        if (v.calibration != nullptr &&
            drr_calibrated_mu(v.calibration, v.calibration_points, double(hu), &m) != DRR_OK)
            throw std::invalid_argument("the CT's calibration curve cannot be evaluated");
        mu[std::size_t(hu + 32768)] = float(m);
    }
    return mu;
}

void run_or_throw(const std::string &command, const std::string &step, const std::string &work_dir) {
    if (std::system(command.c_str()) != 0)
        throw std::runtime_error(step + " failed (its output: " + work_dir + "/plastimatch.log)");
}

}  // namespace

Matrix3 peer_to_room() { return tools::patient_to_room(tools::PatientSetup::hfs); }

drr_view room_view(const PeerView &peer) {
    const Matrix3 s = peer_to_room();
    drr_view view = plastimatch_view(peer.geometry, peer.angle_deg);
    store(ct::times(s, point(view.source_mm)), view.source_mm);
    store(ct::times(s, point(view.detector_center_mm)), view.detector_center_mm);
    store(ct::times(s, point(view.detector_u)), view.detector_u);
    store(ct::times(s, point(view.detector_v)), view.detector_v);
    return view;
}

PeerView peer_view(const drr_view &view, const Point3 &isocenter_peer) {
    const Matrix3 s = peer_to_room();
    const Point3 source = transposed_times(s, point(view.source_mm));
    const Point3 detector = transposed_times(s, point(view.detector_center_mm));
    const Point3 u = transposed_times(s, point(view.detector_u)), v = transposed_times(s, point(view.detector_v));
    PeerView peer;
    const double sad = distance(source, {0, 0, 0});
    const Point3 n{source[0] / sad, source[1] / sad, source[2] / sad};
    if (std::abs(n[2]) > 1e-9)
        throw std::invalid_argument("Plastimatch turns its source about the gantry axis only: the source must lie in "
                                    "the plane through the isocentre normal to it");
    const double sid = distance(source, detector);
    if (distance(detector, {source[0] - sid * n[0], source[1] - sid * n[1], source[2] - sid * n[2]}) > 1e-6 * sid)
        throw std::invalid_argument("Plastimatch centres its detector on the central ray: this view's is not");
    if (distance(u, {-n[1], n[0], 0.0}) > 1e-9 || distance(v, {0.0, 0.0, -1.0}) > 1e-9)
        throw std::invalid_argument("Plastimatch's detector rows run along the gantry axis, row 0 toward the gantry "
                                    "and columns along (gantry axis x source direction): this view's do not");
    peer.geometry.sad_mm = sad;
    peer.geometry.sid_mm = sid;
    peer.geometry.cols = view.cols;
    peer.geometry.rows = view.rows;
    peer.geometry.detector_mm[0] = view.cols * view.pixel_mm[0];
    peer.geometry.detector_mm[1] = view.rows * view.pixel_mm[1];
    store(isocenter_peer, peer.geometry.isocenter_mm);
    peer.angle_deg = std::atan2(-n[1], n[0]) * 180.0 / M_PI;
    return peer;
}

PeerCt peer_ct(const tools::CtInput &ct, const Point3 &isocenter_ct) {
    const drr_volume &v = ct.volume;
    const Matrix3 s = peer_to_room();
    Matrix3 d = ct::identity_matrix;
    if (std::any_of(v.direction, v.direction + 9, [](double x) { return x != 0.0; }))
        std::copy(v.direction, v.direction + 9, d.begin());
    const Matrix3 m = ct::times(transposed(s), d);  // columns: the voxel axes in the peer's world
    // Voxel axis c becomes the peer's axis `axis[c]`, walked forward or backward.
    int axis[3];
    bool backward[3];
    Point3 first = point(v.origin_mm);  // the CT-frame centre of the voxel that becomes (0, 0, 0)
    for (int c = 0; c < 3; ++c) {
        axis[c] = -1;
        for (int r = 0; r < 3; ++r)
            if (std::abs(std::abs(m[std::size_t(3 * r + c)]) - 1.0) < 1e-9) axis[c] = r;
        if (axis[c] < 0 || (c > 0 && axis[c] == axis[0]) || (c > 1 && axis[c] == axis[1]))
            throw std::invalid_argument("Plastimatch ignores a CT's direction: the peer needs voxel axes along the "
                                        "room's axes, this CT's are turned");
        backward[c] = m[std::size_t(3 * axis[c] + c)] < 0;
        if (backward[c])
            for (int r = 0; r < 3; ++r)
                first[std::size_t(r)] += (v.dims[c] - 1) * v.spacing_mm[c] * d[std::size_t(3 * r + c)];
    }
    PeerCt out;
    out.mu.kind = ct::VoxelKind::f32;
    for (int c = 0; c < 3; ++c) {
        out.mu.dims[std::size_t(axis[c])] = v.dims[c];
        out.mu.spacing_mm[std::size_t(axis[c])] = v.spacing_mm[c];
    }
    out.mu.origin_mm = transposed_times(s, first);
    out.mu.f32.resize(out.mu.voxel_count());
    const std::vector<float> table = v.voxel_type == DRR_VOXEL_I16_HU ? mu_of_hu(v) : std::vector<float>();
    const auto *hu = static_cast<const int16_t *>(v.voxels);
    const auto *mu = static_cast<const float *>(v.voxels);
    std::size_t from = 0;
    int index[3];
    for (index[2] = 0; index[2] < v.dims[2]; ++index[2])
        for (index[1] = 0; index[1] < v.dims[1]; ++index[1])
            for (index[0] = 0; index[0] < v.dims[0]; ++index[0], ++from) {
                std::size_t at[3];
                for (int c = 0; c < 3; ++c)
                    at[axis[c]] = std::size_t(backward[c] ? v.dims[c] - 1 - index[c] : index[c]);
                const std::size_t to =
                    at[0] + std::size_t(out.mu.dims[0]) * (at[1] + std::size_t(out.mu.dims[1]) * at[2]);
                out.mu.f32[to] = table.empty() ? mu[from] : table[std::size_t(hu[from] + 32768)];
            }
    out.isocenter = transposed_times(s, isocenter_ct);
    return out;
}

PeerTransform peer_transform(const drr_pose &pose, const Point3 &isocenter_peer) {
    // The moved CT's point q samples the CT at R^T (q - c - t) + c (room frame, c the
    // isocentre), so that the moved CT at the identity pose is the CT at the pose. In the peer's
    // world, with S the peer-to-room rotation: A = S^T R^T S and t' = -S^T R^T t.
    const Matrix3 s = peer_to_room();
    const auto r = tools::pose_rotation(pose);
    Matrix3 rt{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) rt[std::size_t(3 * i + j)] = r[std::size_t(j)][std::size_t(i)];
    PeerTransform xf;
    xf.a = ct::times(transposed(s), ct::times(rt, s));
    const Point3 back = ct::times(rt, Point3{pose.tx_mm, pose.ty_mm, pose.tz_mm});
    const Point3 t = transposed_times(s, back);
    xf.t = {-t[0], -t[1], -t[2]};
    xf.center = isocenter_peer;
    return xf;
}

std::string itk_transform_text(const PeerTransform &xf) {
    std::string text = "#Insight Transform File V1.0\n#Transform 0\nTransform: AffineTransform_double_3_3\nParameters:";
    char number[32];
    for (double x : xf.a) text += (std::snprintf(number, sizeof number, " %.17g", x), number);
    for (double x : xf.t) text += (std::snprintf(number, sizeof number, " %.17g", x), number);
    text += "\nFixedParameters:";
    for (double x : xf.center) text += (std::snprintf(number, sizeof number, " %.17g", x), number);
    return text + "\n";
}

PeerRenderer::PeerRenderer(const tools::CtInput &ct, const Point3 &isocenter_ct, const std::vector<drr_view> &views,
                           std::string work_dir, int threads)
    : ct_(peer_ct(ct, isocenter_ct)), work_dir_(std::move(work_dir)), threads_(threads) {
    for (const drr_view &view : views) views_.push_back(peer_view(view, ct_.isocenter));
    std::filesystem::create_directories(work_dir_);
    ct_path_ = work_dir_ + "/ct.mha";
    io::write_metaimage(ct_path_, ct_.mu, false);
}

std::vector<std::vector<float>> PeerRenderer::render(const drr_pose &pose) {
    const std::string xf_path = work_dir_ + "/xf.tfm", moved_path = work_dir_ + "/moved.mha";
    {
        FILE *file = std::fopen(xf_path.c_str(), "w");
        const std::string text = itk_transform_text(peer_transform(pose, ct_.isocenter));
        if (file == nullptr || std::fputs(text.c_str(), file) < 0 || std::fclose(file) != 0)
            throw std::runtime_error(xf_path + ": write failed");
    }
    // Linear interpolation; what leaves the grid is air (0), what enters it too.
    run_or_throw("plastimatch convert --input '" + ct_path_ + "' --xf '" + xf_path + "' --output-img '" + moved_path +
                     "' --output-type float --interpolation linear --default-value 0 > '" + work_dir_ +
                     "/plastimatch.log' 2>&1",
                 "plastimatch convert --xf", work_dir_);
    std::vector<std::vector<float>> images;
    for (const PeerView &view : views_) {
        auto run = run_plastimatch(moved_path, view.geometry, view.angle_deg, threads_, work_dir_, PeerValues::raw);
        if (!run) throw std::runtime_error("plastimatch drr failed on " + moved_path);
        images.push_back(std::move(run->pixels));
    }
    return images;
}

}  // namespace drr::bench
