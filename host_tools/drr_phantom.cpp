// SPDX-License-Identifier: Apache-2.0
// drr-phantom: writes the embedded default CT (a synthetic chest in HU) or an analytic test
// phantom as MetaImage.
#include <array>
#include <cstdio>

#include <CLI/CLI.hpp>

#include "common/parse.hpp"
#include "common/tool_main.hpp"
#include "io/metaimage.hpp"
#include "phantom/box.hpp"
#include "phantom/torso.hpp"

namespace {

struct Options {
    std::string kind = "torso";
    std::string dims = "256,256,256";
    std::string spacing = "2,2,2";
    std::string origin;
    std::string box_lo;
    std::string box_hi;
    double value = 0.0;
    double background = -1000.0;
    std::string type = "short";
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

int run(const Options &o) {
    using namespace drr;
    const std::array<int, 3> dims = to_ints(tools::parse_triple(o.dims, "--dims"), "--dims");
    const std::array<double, 3> spacing = tools::parse_triple(o.spacing, "--spacing");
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
    } else {
        throw std::invalid_argument("--kind must be torso, box or smooth");
    }
    io::write_metaimage(o.output, volume, o.compress);
    std::printf("wrote %s: %s phantom %dx%dx%d at %g x %g x %g mm\n", o.output.c_str(), o.kind.c_str(), dims[0],
                dims[1], dims[2], spacing[0], spacing[1], spacing[2]);
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    Options o;
    CLI::App app{"drr-phantom: writes a CT phantom as MetaImage. torso: the embedded default CT, a synthetic adult "
                 "chest in int16 HU (x lateral, y head-foot, z anterior), centred on the origin. box: a voxel-aligned "
                 "box of --value in --background (HU for short, mu per mm for float). smooth: float mu, a sum of "
                 "four smooth compact bumps, zero near the faces."};
    app.add_option("--kind", o.kind, "torso, box or smooth")->capture_default_str();
    app.add_option("--dims", o.dims, "voxels along x,y,z")->capture_default_str();
    app.add_option("--spacing", o.spacing, "voxel size along x,y,z, mm")->capture_default_str();
    app.add_option("--origin", o.origin, "box: centre of voxel (0,0,0), mm (default: volume centred on 0)");
    app.add_option("--box-lo", o.box_lo, "box: first voxel i,j,k inside the box");
    app.add_option("--box-hi", o.box_hi, "box: last voxel i,j,k inside the box");
    app.add_option("--value", o.value, "box: value inside")->capture_default_str();
    app.add_option("--background", o.background, "box: value outside")->capture_default_str();
    app.add_option("--type", o.type, "box: short or float voxels")->capture_default_str();
    app.add_flag("--compress", o.compress, "zlib-compress the voxel data");
    app.add_option("-o,--output", o.output, "output .mha (or .mhd + .raw)")->required();
    return drr::tools::parse_and_run(app, argc, argv, "drr-phantom", [&] { return run(o); });
}
