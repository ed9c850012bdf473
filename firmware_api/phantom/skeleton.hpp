// SPDX-License-Identifier: Apache-2.0
#pragma once
// The bones of the synthetic chest: spine, ribs with costal cartilage, sternum, clavicles.
// Internal to the phantom library. HU per tissue in tissue.hpp:
//   vertebral body shell +800, interior +250, discs +80, posterior elements and rib necks +700,
//   rib and clavicle cortex +700 with +250 interior, costal cartilage +120, sternum +400.
#include <vector>

#include "phantom/tissue.hpp"
#include "phantom/tube.hpp"
#include "phantom/vec3.hpp"

namespace drr::phantom::detail {

class Skeleton {
public:
    // Builds the tube lists (transverse processes, rib necks, clavicles); the rest is analytic.
    Skeleton();

    // If CT point p (mm) is bone or cartilage, stores its tissue in `out` and returns true.
    bool at(Vec3 p, Tissue &out) const;

private:
    bool spine_at(Vec3 p, Tissue &out) const;
    bool rib_at(Vec3 p, Tissue &out) const;
    bool sternum_at(Vec3 p, Tissue &out) const;
    bool clavicle_at(Vec3 p, Tissue &out) const;

    int first_vertebra_ = 0;                       // index of vertebra_tubes_[0]
    std::vector<std::vector<Tube>> vertebra_tubes_;  // per vertebra: transverse processes, rib necks
    std::vector<Tube> clavicles_;
};

}  // namespace drr::phantom::detail
