// drr-render: one DRR of a CT (or of the embedded default phantom) to a float TIFF, with an
// optional preview a person can look at.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/ct_input.hpp"
#include "common/median.hpp"
#include "common/parse.hpp"
#include "common/session.hpp"
#include "io/preview.hpp"
#include "io/tiff.hpp"

namespace {

struct Options {
    std::string ct;
    std::string isocenter;
    double sad = 1000.0;
    double sid = 1500.0;
    double gantry = 0.0;
    std::string size = "512x512";
    double pixel = 400.0 / 512.0;
    std::string pose = "0,0,0,0,0,0";
    std::string method = "siddon";
    double step = 0.0;
    int threads = int(std::max(1u, std::thread::hardware_concurrency()));
    std::string units = "hu";
    double mu_water = 0.0;
    double air_threshold = 0.0;
    std::string output;
    std::string preview;
    int repeat = 1;
};

int run(const Options &o) {
    using namespace drr::tools;
    const std::array<int, 2> size = parse_size(o.size);
    const drr_pose pose = parse_pose(o.pose);
    const int32_t method = method_from_name(o.method);

    CtInput ct = load_ct(o.ct, units_from_name(o.units), o.mu_water, o.air_threshold);
    const std::array<double, 3> iso = o.isocenter.empty() ? ct.voxels.centre_mm()
                                                          : parse_triple(o.isocenter, "--isocenter");

    const uint32_t feature = method == DRR_METHOD_SIDDON ? DRR_FEATURE_SIDDON : DRR_FEATURE_TRILINEAR;
    Session session(make_config(o.threads, 1, size[0], size[1], feature, o.step));
    session.set_volume(ct.volume, iso.data());
    drr_view view;
    check(drr_view_from_gantry(o.sad, o.sid, o.gantry, size[0], size[1], o.pixel, &view), "drr_view_from_gantry");
    session.set_view(0, view);

    std::vector<float> image;
    std::vector<double> ms;
    for (int r = 0; r < o.repeat; ++r) {
        const auto start = std::chrono::steady_clock::now();
        session.render(0, method, pose, image);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    }
    drr::io::write_tiff_float(o.output, image.data(), size[0], size[1]);
    if (!o.preview.empty()) drr::io::write_preview(o.preview, image.data(), size[0], size[1]);

    const float peak = *std::max_element(image.begin(), image.end());
    std::printf("%s: %s %dx%d, gantry %.1f deg, %d thread%s: %.2f ms per DRR (median of %d), max line integral %.3f\n",
                ct.description.c_str(), method_name(method), size[0], size[1], o.gantry, o.threads,
                o.threads == 1 ? "" : "s", median(ms), o.repeat, double(peak));
    std::printf("wrote %s%s%s\n", o.output.c_str(), o.preview.empty() ? "" : " and ", o.preview.c_str());
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    Options o;
    CLI::App app{"drr-render: a Digitally Reconstructed Radiograph of a CT, written as a 32-bit float TIFF of "
                 "line integrals (dimensionless). Lengths in mm, angles in degrees; frames as in README.md."};
    app.add_option("--ct", o.ct, "CT as MetaImage (.mha, or .mhd + raw; MET_SHORT or MET_FLOAT, compressed or "
                                 "not); without it, the embedded default torso phantom (256^3 at 2 mm)")
        ->check(CLI::ExistingFile);
    app.add_option("--isocenter", o.isocenter, "x,y,z: CT point put at the isocentre (default: volume centre)");
    app.add_option("--sad", o.sad, "source to isocentre distance, mm")->capture_default_str();
    app.add_option("--sid", o.sid, "source to detector distance, mm")->capture_default_str();
    app.add_option("--gantry", o.gantry, "gantry angle about the room y axis, degrees")->capture_default_str();
    app.add_option("--size", o.size, "detector COLSxROWS in pixels")->capture_default_str();
    app.add_option("--pixel", o.pixel, "detector pixel pitch, mm")->capture_default_str();
    app.add_option("--pose", o.pose, "rx,ry,rz,tx,ty,tz: CT pose in the room, degrees and mm")->capture_default_str();
    app.add_option("--method", o.method, "siddon (exact) or trilinear (fixed step)")->capture_default_str();
    app.add_option("--step", o.step, "trilinear step along the ray, mm (0: smallest voxel spacing)")
        ->capture_default_str();
    app.add_option("--threads", o.threads, "worker threads")->capture_default_str()->check(CLI::Range(1, 256));
    app.add_option("--units", o.units, "what the voxels hold: hu (Hounsfield units) or mu (attenuation per mm)")
        ->capture_default_str();
    app.add_option("--mu-water", o.mu_water, "mu of water per mm for HU (0: 0.02)")->capture_default_str();
    app.add_option("--air-threshold", o.air_threshold,
                   "HU at or below which voxels count as air, left out of the ray box (0: -900)")
        ->capture_default_str();
    app.add_option("-o,--output", o.output, "output TIFF of line integrals (32-bit float)")->required();
    app.add_option("--preview", o.preview, "windowed preview: .png (8-bit) or .tif (16-bit), bone bright");
    app.add_option("--repeat", o.repeat, "render this many times and report the median time")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));
    CLI11_PARSE(app, argc, argv);
    try {
        return run(o);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "drr-render: %s\n", e.what());
        return 1;
    }
}
