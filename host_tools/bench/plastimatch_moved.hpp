// SPDX-License-Identifier: Apache-2.0
#pragma once
// Radiographs that Plastimatch renders of a CT that Plastimatch moves: the registration
// benchmarks' check that no convention error is shared between the renderer of the radiographs
// and the registration (see shared PLASTIMATCH.md for the program's geometry).
//
// Plastimatch turns its source about its world z axis and ignores a MetaImage's direction, so the
// CT is handed to it as float mu per mm on an axis-aligned grid in DICOM's patient frame of a
// head-first-supine patient (x left, y posterior, z superior: its z is the room's gantry axis).
// A truth pose is written as an ITK affine transform that `plastimatch convert --xf` resamples
// the CT by; `plastimatch drr -P none -i exact` then renders the moved CT at the scene's views.
#include <array>
#include <string>
#include <vector>

#include "bench/plastimatch_peer.hpp"
#include "common/ct_input.hpp"
#include "drr/drr.h"

namespace drr::bench {

using Point3 = std::array<double, 3>;

// The rotation from the peer's world (patient frame, head first supine) to the room frame.
ct::Matrix3 peer_to_room();

// One of the scene's views as Plastimatch's options give it (isocentre in the peer's world).
struct PeerView {
    PeerGeometry geometry;
    double angle_deg = 0.0;
};

// The view Plastimatch renders with `peer`, in the room frame (isocentre at the room origin).
drr_view room_view(const PeerView &peer);

// The options that make Plastimatch render `view` (room frame, isocentre at the origin) when the
// isocentre lies at `isocenter_peer` of its world. Throws std::invalid_argument, saying what
// differs, when no options can: the source must lie in the plane through the isocentre normal to
// the gantry axis, the detector centred on the central ray with rows along the gantry axis.
PeerView peer_view(const drr_view &view, const Point3 &isocenter_peer);

// The CT as Plastimatch reads it: float mu per mm (as the firmware evaluates the voxels: linear
// formula or calibration curve) on an axis-aligned grid of the peer's world, and the isocentre
// there. The voxels are those of `ct` permuted and mirrored, none resampled; throws
// std::invalid_argument when the CT's voxel axes do not lie along the room's axes.
struct PeerCt {
    ct::Volume mu;
    Point3 isocenter{};
};
PeerCt peer_ct(const tools::CtInput &ct, const Point3 &isocenter_ct);

// The transform `plastimatch convert --xf` reads (ITK's AffineTransform_double_3_3): it maps each
// point q of the moved CT's grid to the point A (q - C) + C + t of the CT it samples, so that the
// moved CT at the identity pose is the CT at `pose`. A row-major.
struct PeerTransform {
    std::array<double, 9> a{};
    Point3 t{}, center{};
};
PeerTransform peer_transform(const drr_pose &pose, const Point3 &isocenter_peer);
std::string itk_transform_text(const PeerTransform &xf);

// Renders the CT at `pose` through Plastimatch at each of `views`: writes ct.mha once per
// PeerCt (the caller's `ct_path`), the transform and the moved CT in `work_dir`, and returns each
// view's line integrals (row 0 first). Throws std::runtime_error naming the step that failed.
class PeerRenderer {
  public:
    PeerRenderer(const tools::CtInput &ct, const Point3 &isocenter_ct, const std::vector<drr_view> &views,
                 std::string work_dir, int threads);
    std::vector<std::vector<float>> render(const drr_pose &pose);
    const std::vector<PeerView> &views() const { return views_; }

  private:
    PeerCt ct_;
    std::vector<PeerView> views_;
    std::string work_dir_, ct_path_;
    int threads_;
};

}  // namespace drr::bench
