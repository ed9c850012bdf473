// SPDX-License-Identifier: Apache-2.0
#pragma once
// The analytic synthetic chest: which tissue, and what HU, at any CT point (mm). Internal to the
// phantom library; make_torso samples it on a grid.
#include <cstdint>
#include <vector>

#include "phantom/skeleton.hpp"
#include "phantom/tissue.hpp"
#include "phantom/tube.hpp"
#include "phantom/vec3.hpp"

namespace drr::phantom::detail {

struct Sample {
    Tissue tissue;
    double hu;
};

class ChestModel {
public:
    // Builds the airways, great vessels and the pulmonary vessel trees. Reading a built model from
    // several threads at once is safe.
    ChestModel();

    // Indices of the pulmonary vessel tubes that may reach within `margin` mm of the voxel row
    // {y, z}; replaces the contents of `ids`. at() tests only these, which keeps it fast.
    void vessels_near_row(double y, double z, double margin, std::vector<std::uint16_t> &ids) const;

    // Tissue and HU at CT point p; `vessel_ids` from vessels_near_row for p's row (with a margin
    // covering how far p may be from the row).
    Sample at(Vec3 p, const std::vector<std::uint16_t> &vessel_ids) const;

private:
    bool in_mediastinum(Vec3 p) const;
    bool in_lung_space(Vec3 p) const;  // in the cavity, above the diaphragm, not mediastinum
    Sample abdomen_at(Vec3 p, double dome) const;

    Skeleton skeleton_;
    std::vector<Tube> airways_;
    std::vector<Tube> great_vessels_;
    std::vector<Tube> vessels_;
};

}  // namespace drr::phantom::detail
