// SPDX-License-Identifier: Apache-2.0
#pragma once
// Small dense objects painted into an existing int16 HU volume with partial volume: the spheres
// of the detail phantom and the metal of the metal phantom. Internal to the phantom library.
#include "phantom/ct_volume.hpp"
#include "phantom/tube.hpp"

namespace drr::phantom::detail {

// Sub-samples per voxel and axis. Inserts are a few voxels across, so a voxel half inside must
// hold half the insert's HU, or a 2 mm sphere at 1 mm voxels comes out as a cube. 8^3 gives the
// inside fraction in steps of 1/512 and a 2 mm sphere's HU sum at 1 mm voxels within 1% of its
// volume (4^3 was 4.5% off: too few lattice points inside); inserts are small, so it is cheap.
constexpr int insert_subsamples = 8;

// For every voxel of the i16 volume `vol` (identity direction) that the tube `t` reaches (a
// degenerate tube, a == b, is a sphere), with f the fraction of its insert_subsamples^3 regular
// sub-samples inside (tube_depth >= 0): voxel = f * hu + (1 - f) * voxel, rounded and clamped to
// int16 (steel above +32767 HU is clipped as a scanner clips it). Voxels it does not reach keep
// their bits.
void paint_tube(ct::Volume &vol, const Tube &t, double hu);

}  // namespace drr::phantom::detail
