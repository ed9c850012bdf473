// SPDX-License-Identifier: Apache-2.0
// The clinic's beam through the tools: a calibration curve (a CSV given to drr-render, or a curve
// in a scene file) replaces the linear formula, and a view's output (beam-hardening mapping,
// intensity) maps every pixel, as the closed form says; mistakes are refused naming the point or key.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "cli_support.hpp"
#include "io/tiff.hpp"

namespace {

using namespace drr::test;

void write_text(const std::string &path, const std::string &text) { std::ofstream(path) << text; }

// dir/box.mha: 32^3 voxels of 2 mm, a block of voxels 8..23 (32 mm) at `hu` in air, which the
// central ray of a gantry-0 view crosses.
void write_box(const Workdir &dir, int hu) {
    REQUIRE(run(phantom_tool + " --kind box --dims 32,32,32 --spacing 2,2,2 --box-lo 8,8,8 --box-hi 23,23,23 --value " +
                std::to_string(hu) + " --background -1000 -o " + dir / "box.mha")
                .exit_code == 0);
}

// drr-render of the scene file `json` (written as dir/name) to dir/name.tif.
Result render_scene(const Workdir &dir, const std::string &name, const std::string &json) {
    write_text(dir / name, json);
    return run(render_tool + " --scene " + dir / name + " -o " + dir / (name + ".tif"));
}

// A run that failed, saying `words`.
void check_refused(const Result &r, const std::string &words) {
    CHECK(r.exit_code != 0);
    CHECK_MESSAGE(r.output.find(words) != std::string::npos, r.output);
}

// The central pixel of a 9x7 gantry-0 DRR of `ct` with `options`.
float central_pixel(const Workdir &dir, const std::string &arguments) {
    const Result r = run(render_tool + arguments + " --size 9x7 --pixel 1 -o " + dir / "c.tif");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    return drr::io::read_tiff_image(dir / "c.tif").pixels[3 * 9 + 4];
}

TEST_CASE("drr-render --calibration: a box of one HU gives the curve's mu there times its thickness") {
    Workdir dir;
    // A block of voxels 8..23 of 2 mm (32 mm) at `hu` in air, crossed by the central ray.
    write_text(dir / "curve.csv",
               "# water and bone of our 120 kV beam\nHU, mu_per_mm\n-1000, 0\n0, 0.0195\n1000;0.0305\n"
               "3000\t0.058\n");
    for (int hu : {-500, 0, 600, 2000}) {
        CAPTURE(hu);
        const std::string ct = dir / "box.mha";
        write_box(dir, hu);
        const double mu = hu < 0       ? 0.0195 * (hu + 1000) / 1000.0
                          : hu <= 1000 ? 0.0195 + (0.0305 - 0.0195) * hu / 1000.0
                                       : 0.0305 + (0.058 - 0.0305) * (hu - 1000) / 2000.0;
        CHECK(double(central_pixel(dir, " --ct " + ct + " --calibration " + dir / "curve.csv")) ==
              doctest::Approx(32.0 * mu).epsilon(1e-6));
        // The linear formula, for comparison: mu_water (1 + HU / 1000).
        CHECK(double(central_pixel(dir, " --ct " + ct)) ==
              doctest::Approx(32.0 * 0.02 * (1 + hu / 1000.0)).epsilon(1e-6));
        // The same curve in a scene file.
        const Result r = render_scene(dir, "scene.json", R"({"ct": {"file": "box.mha", "calibration": [[-1000, 0],
                   [0, 0.0195], [1000, 0.0305], [3000, 0.058]]}, "views": [{"gantry_deg": 0, "sad_mm": 1000,
                   "sid_mm": 1500, "cols": 9, "rows": 7, "pixel_mm": 1}]})");
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        CHECK(double(drr::io::read_tiff_image(dir / "scene.json.tif").pixels[3 * 9 + 4]) ==
              doctest::Approx(32.0 * mu).epsilon(1e-6));
    }
}

TEST_CASE("Calibration curves that are no curve are refused, naming the file, line or point") {
    Workdir dir;
    write_box(dir, 0);
    const auto refused = [&](const std::string &csv, const std::string &extra, const std::string &words) {
        INFO(csv);
        write_text(dir / "bad.csv", csv);
        check_refused(run(render_tool + " --ct " + dir / "box.mha" + " --calibration " + dir / "bad.csv" + extra +
                          " --size 4x4 -o " + dir / "x.tif"),
                      words);
    };
    refused("-1000,0\n500,0.02\n100,0.03\n", "", "point 3 (HU 100, mu 0.03 per mm): HU must increase");
    refused("-1000,0\n0,-0.02\n", "", "point 2 (HU 0, mu -0.02 per mm): an attenuation is not negative");
    refused("-1000,0\n0,nan\n", "", "point 2 (HU 0, mu nan per mm): not finite");
    refused("-1000,0\n0,0.02\n1000,0.002\n", "", "point 3 (HU 1000, mu 0.002 per mm): mu must not fall as HU rise");
    refused("-1000,0\n0,200\n", "", "above 100");
    refused("0,0.02\n", "", "has 2 to 64 points, this one 1");
    refused("-1000,0\n0,0.02,7\n", "", "line 2 is not two numbers (HU, mu per mm)");
    refused("-1000,0\nwater,0.02\n", "", "line 2 is not two numbers");
    refused("# nothing\n", "", "holds no point of a calibration curve");
    refused("-1000,0\n0,0.02\n", " --units mu", "a calibration curve maps HU: it needs units hu");
    refused("-1000,0\n0,0.02\n", " --mu-water 0.019", "replaces the linear formula: leave mu of water at 0");
    check_refused(
        render_scene(dir, "scene.json", R"({"ct": {"file": "box.mha", "calibration": [[0, 0.02], [-1000, 0]]}})"),
        ".ct.calibration: point 2 (HU -1000, mu 0 per mm): HU must increase");
}

TEST_CASE("drr-render --bh-polynomial and --intensity, and a scene view's output, map each pixel as drr.h says") {
    Workdir dir;
    write_box(dir, 0);
    const double p = 0.02 * 32.0;  // the central ray's line integral
    const double mapped = 0.97 * p - 0.02 * p * p;
    CHECK(double(central_pixel(dir, " --ct " + dir / "box.mha" + " --bh-polynomial 0.97,-0.02")) ==
          doctest::Approx(mapped).epsilon(1e-6));
    CHECK(double(central_pixel(dir, " --ct " + dir / "box.mha" + " --bh-polynomial 0.97,-0.02 --intensity 4095")) ==
          doctest::Approx(4095.0 * std::exp(-mapped)).epsilon(1e-6));
    const Result r = render_scene(dir, "scene.json", R"({"ct": {"file": "box.mha"}, "views": [{"gantry_deg": 0,
               "sad_mm": 1000, "sid_mm": 1500, "cols": 9, "rows": 7, "pixel_mm": 1, "output": {"table": [[0, 0],
               [0.5, 0.49], [1, 0.95]], "intensity_scale": 100}}]})");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    const double table = 0.49 + (p - 0.5) / 0.5 * (0.95 - 0.49);
    CHECK(double(drr::io::read_tiff_image(dir / "scene.json.tif").pixels[3 * 9 + 4]) ==
          doctest::Approx(100.0 * std::exp(-table)).epsilon(1e-6));
    // Mistakes are named by their key.
    check_refused(render_scene(dir, "bad.json", R"({"ct": {"file": "box.mha"}, "views": [{"gantry_deg": 0,
                  "sad_mm": 1000, "sid_mm": 1500, "cols": 9, "rows": 7, "pixel_mm": 1, "output": {"table": [[0, 0],
                  [0, 1]]}}]})"),
                  ".views[0].output.table[1]: line integrals must be >= 0 and increase");
}

}  // namespace
