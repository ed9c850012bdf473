// SPDX-License-Identifier: Apache-2.0
#pragma once
// The tissue classes of the synthetic chest and their Hounsfield units. Internal to the phantom
// library; the table is repeated in torso.hpp for users.
#include <cstdint>

namespace drr::phantom::detail {

enum class Tissue : std::uint8_t {
    outside_air,     // -1000  around the body
    internal_air,    // -1000  trachea, bronchi, gastric gas bubble
    skin,            //   +30
    fat,             //  -100  subcutaneous fat
    soft,            //   +40  muscle, mediastinum, heart and great vessels, diaphragm, bowel
    lung,            //  -850  parenchyma, plus a smooth texture of at most +-45 (see chest_model.cpp)
    vessel,          //   +40  pulmonary vessels inside the lungs
    liver,           //   +60
    spleen,          //   +50
    spine_cortex,    //  +800  vertebral body shell and end plates
    cancellous,      //  +250  vertebral body interior
    disc,            //   +80  intervertebral discs
    posterior_arch,  //  +700  pedicles, laminae, transverse and spinous processes, rib necks
    cortical,        //  +700  rib and clavicle cortex
    marrow,          //  +250  rib and clavicle interior
    cartilage,       //  +120  costal cartilage
    sternum,         //  +400
    count
};

// Nominal HU of a tissue (lung: the mean before texture).
constexpr double tissue_hu(Tissue t) {
    switch (t) {
        case Tissue::outside_air: return -1000;
        case Tissue::internal_air: return -1000;
        case Tissue::skin: return 30;
        case Tissue::fat: return -100;
        case Tissue::soft: return 40;
        case Tissue::lung: return -850;
        case Tissue::vessel: return 40;
        case Tissue::liver: return 60;
        case Tissue::spleen: return 50;
        case Tissue::spine_cortex: return 800;
        case Tissue::cancellous: return 250;
        case Tissue::disc: return 80;
        case Tissue::posterior_arch: return 700;
        case Tissue::cortical: return 700;
        case Tissue::marrow: return 250;
        case Tissue::cartilage: return 120;
        case Tissue::sternum: return 400;
        case Tissue::count: break;
    }
    return -1000;
}

}  // namespace drr::phantom::detail
