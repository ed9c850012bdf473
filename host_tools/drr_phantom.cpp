// SPDX-License-Identifier: Apache-2.0
// drr-phantom: writes the embedded default CT (a synthetic chest in HU), an analytic test
// phantom, or one of the validation set's CTs unlike the chest (blocks, detail, metal) as
// MetaImage.
#include <array>
#include <cstdint>
#include <cstdio>

#include <CLI/CLI.hpp>

#include "common/parse.hpp"
#include "common/tool_main.hpp"
#include "io/metaimage.hpp"
#include "phantom/blocks.hpp"
#include "phantom/box.hpp"
#include "phantom/ct_noise.hpp"
#include "phantom/fine_detail.hpp"
#include "phantom/metal.hpp"
#include "phantom/torso.hpp"

namespace {

struct Options {
    std::string kind = "torso";
    std::string dims = "256,256,256";
    std::string spacing;  // "": the kind's default (default_spacing)
    std::string origin;
    std::string box_lo;
    std::string box_hi;
    double value = 0.0;
    double background = -1000.0;
    std::string type = "short";
    double noise_hu = 0.0;
    bool noise_given = false;  // else the kind's default (default_noise_hu)
    std::uint64_t seed = 1;
    bool compress = false;
    std::string output;
};

std::array<int, 3> to_ints(const std::array<double, 3> &v, const std::string &what) {
    std::array<int, 3> out{};
    for (int a = 0; a < 3; ++a) {
        if (v[a] != double(int(v[a]))) throw std::invalid_argument(what + " needs whole numbers");
        out[a] = int(v[a]);
    }
    return out;
}

// The detail phantom's small spheres and 1-voxel plates want a finer voxel than the chest; 256^3
// of 1 mm still holds its 200 mm water cylinder.
std::string default_spacing(const std::string &kind) { return kind == "detail" ? "1,1,1" : "2,2,2"; }

// Metal comes with a clinic's CT noise; the other kinds are noise-free unless asked.
double default_noise_hu(const std::string &kind) { return kind == "metal" ? 20.0 : 0.0; }

int run(const Options &o) {
    using namespace drr;
    const std::array<int, 3> dims = to_ints(tools::parse_triple(o.dims, "--dims"), "--dims");
    const std::array<double, 3> spacing =
        tools::parse_triple(o.spacing.empty() ? default_spacing(o.kind) : o.spacing, "--spacing");
    const double noise_hu = o.noise_given ? o.noise_hu : default_noise_hu(o.kind);
    const bool noisy_kind = o.kind == "blocks" || o.kind == "detail" || o.kind == "metal";
    if (noise_hu != 0.0 && !noisy_kind)
        throw std::invalid_argument("--noise-hu is for --kind blocks, detail or metal (torso, box and smooth stay as they are)");
    ct::Volume volume;
    if (o.kind == "torso") {
        volume = phantom::make_torso(dims, spacing);
    } else if (o.kind == "smooth") {
        volume = phantom::make_smooth_phantom(dims, spacing);
    } else if (o.kind == "box") {
        if (o.box_lo.empty() || o.box_hi.empty()) throw std::invalid_argument("--kind box needs --box-lo and --box-hi");
        if (o.type != "short" && o.type != "float") throw std::invalid_argument("--type must be short or float");
        std::array<double, 3> origin{};
        for (int a = 0; a < 3; ++a) origin[a] = -0.5 * double(dims[a] - 1) * spacing[a];
        if (!o.origin.empty()) origin = tools::parse_triple(o.origin, "--origin");
        volume = phantom::make_box_phantom(dims, spacing, origin, to_ints(tools::parse_triple(o.box_lo, "--box-lo"), "--box-lo"),
                                           to_ints(tools::parse_triple(o.box_hi, "--box-hi"), "--box-hi"), o.value,
                                           o.type == "short" ? ct::VoxelKind::i16 : ct::VoxelKind::f32, o.background);
    } else if (o.kind == "blocks") {
        volume = phantom::make_blocks_phantom(dims, spacing);
    } else if (o.kind == "detail") {
        std::array<double, 3> origin{};
        for (int a = 0; a < 3; ++a) origin[a] = -0.5 * double(dims[a] - 1) * spacing[a];
        volume = phantom::make_detail_phantom(dims, spacing, origin);
    } else if (o.kind == "metal") {
        volume = phantom::make_metal_phantom(dims, spacing);
    } else {
        throw std::invalid_argument("--kind must be torso, box, smooth, blocks, detail or metal");
    }
    if (noisy_kind) phantom::add_ct_noise(volume, noise_hu, o.seed);
    io::write_metaimage(o.output, volume, o.compress);
    std::printf("wrote %s: %s phantom %dx%dx%d at %g x %g x %g mm", o.output.c_str(), o.kind.c_str(), dims[0], dims[1],
                dims[2], spacing[0], spacing[1], spacing[2]);
    if (noise_hu > 0.0) std::printf(", noise %g HU (seed %llu)", noise_hu, static_cast<unsigned long long>(o.seed));
    std::printf("\n");
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    Options o;
    CLI::App app{"drr-phantom: writes a CT phantom as MetaImage. torso: the embedded default CT, a synthetic adult "
                 "chest in int16 HU (x lateral, y head-foot, z anterior), centred on the origin. box: a voxel-aligned "
                 "box of --value in --background (HU for short, mu per mm for float). smooth: float mu, a sum of "
                 "four smooth compact bumps, zero near the faces. The validation set (int16 HU, same axes, centred): "
                 "blocks: a 304 x 208 mm water box long in y with a +1200 HU bone block and a -700 HU lung block, "
                 "all faces flat and voxel-aligned; detail: a water cylinder (radius 100 mm) with 1- and 2-voxel "
                 "plates of +1000..+2000 HU and spheres of 2-6 mm at +1000 and +2000 HU; metal: the torso with "
                 "titanium spinal rods and pedicle screws (+7500 HU) and a steel marker (clipped at +32767), plus "
                 "seeded CT noise. Layouts: firmware_api/phantom/blocks.hpp, fine_detail.hpp, metal.hpp."};
    app.add_option("--kind", o.kind, "torso, box, smooth, blocks, detail or metal")->capture_default_str();
    app.add_option("--dims", o.dims, "voxels along x,y,z")->capture_default_str();
    app.add_option("--spacing", o.spacing, "voxel size along x,y,z, mm (default 2,2,2; detail: 1,1,1)");
    app.add_option("--origin", o.origin, "box: centre of voxel (0,0,0), mm (default: volume centred on 0)");
    app.add_option("--box-lo", o.box_lo, "box: first voxel i,j,k inside the box");
    app.add_option("--box-hi", o.box_hi, "box: last voxel i,j,k inside the box");
    app.add_option("--value", o.value, "box: value inside")->capture_default_str();
    app.add_option("--background", o.background, "box: value outside")->capture_default_str();
    app.add_option("--type", o.type, "box: short or float voxels")->capture_default_str();
    app.add_option("--noise-hu", o.noise_hu,
                   "blocks, detail, metal: standard deviation of the seeded CT noise added to every voxel, HU, "
                   "0..1000 (default 20 for metal, 0 otherwise)");
    app.add_option("--seed", o.seed, "blocks, detail, metal: the noise's seed (same seed, same bytes)")->capture_default_str();
    app.add_flag("--compress", o.compress, "zlib-compress the voxel data");
    app.add_option("-o,--output", o.output, "output .mha (or .mhd + .raw)")->required();
    return drr::tools::parse_and_run(app, argc, argv, "drr-phantom", [&] {
        o.noise_given = app.count("--noise-hu") > 0;
        return run(o);
    });
}
