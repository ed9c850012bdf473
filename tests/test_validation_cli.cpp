// SPDX-License-Identifier: Apache-2.0
// The validation set end to end (issue 18): drr-phantom --kind blocks, detail and metal with their
// noise options, and the scene files of host_tools/scenes/validation, which must plan and render
// with the phantoms beside them (small grids here: the scenes do not depend on the CT's size).
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "io/metaimage.hpp"
#include "io/tiff.hpp"

namespace fs = std::filesystem;
using namespace drr::test;

namespace {

std::string bytes_of(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

const std::vector<std::string> scene_names = {"torso", "blocks", "detail", "metal"};

}  // namespace

TEST_CASE("drr-phantom --kind blocks, detail, metal: int16 HU volumes at their default spacings") {
    Workdir dir;
    for (const std::string kind : {"blocks", "detail", "metal"}) {
        CAPTURE(kind);
        const Result made = run(phantom_tool + " --kind " + kind + " --dims 40,48,96 -o " + dir / (kind + ".mha"));
        REQUIRE_MESSAGE(made.exit_code == 0, made.output);
        const drr::ct::Volume v = drr::io::read_metaimage(dir / (kind + ".mha"));
        CHECK(v.kind == drr::ct::VoxelKind::i16);
        CHECK(v.dims == std::array<int, 3>{40, 48, 96});
        // The detail phantom's 1-voxel plates and small spheres want 1 mm voxels by default.
        CHECK(v.spacing_mm[0] == (kind == "detail" ? 1.0 : 2.0));
        CHECK(v.origin_mm[0] == doctest::Approx(-19.5 * v.spacing_mm[0]));
        const std::int16_t hi = *std::max_element(v.i16.begin(), v.i16.end());
        if (kind == "blocks") {  // noise-free by default: the table's values alone, the bone block's the largest
            CHECK(std::all_of(v.i16.begin(), v.i16.end(),
                              [](std::int16_t hu) { return hu == -1000 || hu == 0 || hu == 1200 || hu == -700; }));
            CHECK(hi == 1200);
        }
        if (kind == "metal") {  // the rods (x +-25, z -77) and screws lie inside x +-40, z +-96 mm
            CHECK(hi >= 7500);
            CHECK(made.output.find("noise 20 HU (seed 1)") != std::string::npos);
        }
    }
}

TEST_CASE("drr-phantom --seed: the same seed writes the same bytes on any thread count, another seed others") {
    Workdir dir;
    const std::string base = phantom_tool + " --kind metal --dims 32,32,32 --spacing 8,8,8 --noise-hu 20 ";
    REQUIRE(run("OMP_NUM_THREADS=1 " + base + "--seed 5 -o " + dir / "a.mha").exit_code == 0);
    REQUIRE(run("OMP_NUM_THREADS=2 " + base + "--seed 5 -o " + dir / "b.mha").exit_code == 0);
    REQUIRE(run(base + "--seed 6 -o " + dir / "c.mha").exit_code == 0);
    REQUIRE(run(phantom_tool + " --kind metal --dims 32,32,32 --spacing 8,8,8 --noise-hu 0 -o " + dir / "d.mha").exit_code == 0);
    CHECK(bytes_of(dir / "a.mha") == bytes_of(dir / "b.mha"));
    CHECK(bytes_of(dir / "a.mha") != bytes_of(dir / "c.mha"));
    CHECK(bytes_of(dir / "a.mha") != bytes_of(dir / "d.mha"));
    // Noise is for the validation kinds only: the torso, box and smooth phantoms keep their bits.
    const Result torso = run(phantom_tool + " --kind torso --dims 8,8,8 --noise-hu 5 -o " + dir / "t.mha");
    CHECK(torso.exit_code != 0);
    CHECK(torso.output.find("--noise-hu") != std::string::npos);
    const Result negative = run(phantom_tool + " --kind blocks --dims 8,8,8 --noise-hu -1 -o " + dir / "n.mha");
    CHECK(negative.exit_code != 0);
    CHECK(negative.output.find("sigma") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "t.mha"));
    CHECK_FALSE(fs::exists(dir / "n.mha"));
}

TEST_CASE("The validation scenes plan their slabs and render every view with the phantoms beside them") {
    Workdir dir;
    const fs::path scenes = fs::path(source_dir) / "host_tools" / "scenes" / "validation";
    for (const std::string &name : scene_names)
        for (const std::string suffix : {"", "_wide"})
            fs::copy_file(scenes / (name + suffix + ".json"), dir / (name + suffix + ".json"));
    // Small stand-ins for what toolchain/validation_set.sh writes at full size.
    for (const std::string kind : {"blocks", "detail", "metal"})
        REQUIRE(run(phantom_tool + " --kind " + kind + " --dims 48,48,48 --spacing 6,6,6 -o " + dir / (kind + ".mha"))
                    .exit_code == 0);
    for (const std::string &name : scene_names)
        for (const std::string suffix : {"", "_wide"}) {
            CAPTURE(name + suffix);
            const Result plan = run(slab_tool + " --scene " + dir / (name + suffix + ".json") + " --plan");
            REQUIRE_MESSAGE(plan.exit_code == 0, plan.output);
            // Three views: AP, lateral, oblique.
            CHECK(plan.output.find("view 2: slab") != std::string::npos);
            CHECK(plan.output.find("view 3") == std::string::npos);
        }
    // The embedded torso costs half a second a tool; the others render each view.
    for (const std::string &name : {std::string("blocks"), std::string("detail"), std::string("metal")})
        for (const std::string view : {"0", "1", "2"}) {
            CAPTURE(name);
            CAPTURE(view);
            const Result rendered = run(render_tool + " --scene " + dir / (name + ".json") + " --view " + view +
                                        " --method siddon -o " + dir / "v.tif");
            REQUIRE_MESSAGE(rendered.exit_code == 0, rendered.output);
            const drr::io::Image image = drr::io::read_tiff_image(dir / "v.tif");
            CHECK(image.cols == 512);
            CHECK(image.rows == 512);
            // The 288 mm phantom fills the middle of the 267 mm field at the isocentre.
            CHECK(image.pixels[256 * 512 + 256] > 1.0f);
        }
}
