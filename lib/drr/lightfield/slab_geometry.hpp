// SPDX-License-Identifier: Apache-2.0
#pragma once
// The two-plane parameterisation of one view's light slab, in the CT frame.
//
// Both planes are parallel to the view's detector (normal n along the beam, from the source
// towards the detector): the focal plane (u, v) through the source at the identity pose, the
// image plane (s, t) through the isocentre. A ray is the pair of points where it crosses them.
// Why there: every ray of one pose passes within millimetres of its source, so a pose's rays
// share nearly one (u, v) and the image reads a thin slice of the slab; and rays that differ in
// (u, v) pivot about their (s, t) point in the middle of the volume, so neighbouring samples stay
// close where the attenuation is (0.15 x du apart at 150 mm from the isocentre for SAD 1000).
// Planes parallel to the detector map the pixel rays of the identity pose to a regular (s, t)
// lattice, which the image grid is aligned to; the focal grid holds u = v = 0, the source. So at
// the identity pose every pixel's ray is a slab sample.
#include "drr/common/geometry.hpp"
#include "drr/common/status.hpp"
#include "drr/common/types.hpp"

namespace drr {

// Bounds of the poses a registration may try, as in Pose (degrees, mm); lo <= hi on every axis.
struct SearchSpace {
    double lo[6];  // rx, ry, rz, tx, ty, tz
    double hi[6];
};

// Sample spacing: du = dv on the focal plane, ds = dt on the image plane (mm).
struct SlabSampling {
    double focal_mm;
    double image_mm;
};

// Samples k = 0 .. count - 1 along one slab axis sit at first + k * step (mm, in the plane).
struct SlabAxis {
    double first = 0.0;
    double step = 1.0;
    int count = 0;
};

struct SlabGeometry {
    Vec3 normal = Vec3::UnitZ();        // unit, from the source towards the detector
    Vec3 axis_u = Vec3::UnitX();        // unit, the detector's u: the first in-plane axis of both planes
    Vec3 axis_v = Vec3::UnitY();        // unit, the detector's v
    Vec3 focal_origin = Vec3::Zero();  // the source at the identity pose: u = v = 0
    Vec3 image_origin = Vec3::Zero();  // the isocentre: s = t = 0
    SlabAxis u, v, s, t;

    double samples() const { return double(u.count) * v.count * s.count * t.count; }
};

// Whether the box [low, high] lies wholly beyond the source and before the detector plane of
// `fan`: then every pixel's source-to-pixel segment holds the whole chord of its line through
// the box, which is what a slab sample integrates.
bool box_between_source_and_detector(const RayFan &fan, const Vec3 &low, const Vec3 &high);

// Where a line crosses the two planes, in slab coordinates (mm).
struct SlabRay {
    double u, v, s, t;
};

// The line from `from` towards `to` (CT frame); false when it runs parallel to the planes or
// away from the detector side.
bool slab_ray_of_line(const SlabGeometry &g, const Vec3 &from, const Vec3 &to, SlabRay *out);

// The line of sample (iu, iv, is, it): its points on the focal and on the image plane.
void slab_sample_line(const SlabGeometry &g, int iu, int iv, int is, int it, Vec3 *focal, Vec3 *image);

// Depth along the normal, from the focal plane, of a plane beyond the volume box (its deepest
// corner plus 1 mm): lines cut there hold their whole chord through the volume.
double slab_far_depth(const SlabGeometry &g, const Vec3 &grid_low, const Vec3 &grid_high);

// The lines of slice (iu, iv) as a fan of rays: from the focal sample to the image lattice pushed
// out to `far_depth`, column is and row it. Rendered with Siddon it gives the slice's samples in
// slab order (s fastest), each the integral along the whole line.
RayFan slab_slice_fan(const SlabGeometry &g, int iu, int iv, double far_depth);

// The planes of `view`'s slab for a CT placed about `isocenter_ct`: normal, axes and origins of g
// (the sample axes are left as they are).
void slab_frame(const ViewDesc &view, const Vec3 &isocenter_ct, SlabGeometry *g);

// Most samples along one slab axis, and in a whole slab (the payload's index must fit 2^40).
inline constexpr int max_slab_axis_samples = 1 << 20;
inline constexpr double max_slab_samples = 1099511627776.0;

// Plans the slab of `view` for a CT placed about `isocenter_ct`, covering every ray of every pose
// in `search` plus one sample on every side. Poses are sampled on a grid (9 angles per rotation
// axis, both ends of each translation axis, every combination; rays are affine in the
// translation, so its ends bound them); the sample of margin covers what lies between the
// angles, and rendering checks each pose's coverage anyway.
// Errors: argument (bounds reversed, spacing not positive, too many samples), not_finite,
// geometry (a pose whose volume box does not lie wholly between its source and detector plane:
// the slab holds whole-line integrals, which equal a DRR's source-to-pixel segment only there).
Status plan_slab_geometry(const ViewDesc &view, const Vec3 &isocenter_ct, const SearchSpace &search,
                          const SlabSampling &sampling, const Vec3 &grid_low, const Vec3 &grid_high,
                          SlabGeometry *out);

}  // namespace drr
