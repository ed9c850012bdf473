// The command-line tools end to end: a box phantom written by drr-phantom, rendered by
// drr-render, its TIFF read back with libtiff and checked against the closed form.
#include <doctest/doctest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "io/tiff.hpp"

namespace fs = std::filesystem;

namespace {

struct Result {
    int exit_code;
    std::string output;  // stdout and stderr
};

Result run(const std::string &command) {
    Result result{-1, ""};
    FILE *pipe = popen((command + " 2>&1").c_str(), "r");
    REQUIRE(pipe != nullptr);
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) result.output += buffer;
    const int status = pclose(pipe);
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return result;
}

struct Workdir {
    fs::path path = fs::temp_directory_path() / ("drr-cli-test-" + std::to_string(::getpid()));
    Workdir() { fs::create_directories(path); }
    ~Workdir() { fs::remove_all(path); }
    std::string operator/(const std::string &name) const { return (path / name).string(); }
};

const std::string phantom_tool = DRR_PHANTOM_EXE;
const std::string render_tool = DRR_RENDER_EXE;
const std::string bench_tool = DRR_BENCH_EXE;

}  // namespace

TEST_CASE("drr-phantom and drr-render: a water box gives mu_water times its thickness") {
    Workdir dir;
    // 32^3 voxels of 2 mm; water box of voxels 8..23: 32 mm thick, centred on the volume.
    const Result made = run(phantom_tool + " --kind box --dims 32,32,32 --spacing 2,2,2 --box-lo 8,8,8 "
                                           "--box-hi 23,23,23 --value 0 --background -1000 --compress -o " +
                            dir / "box.mha");
    REQUIRE_MESSAGE(made.exit_code == 0, made.output);

    for (const std::string method : {"siddon", "trilinear"}) {
        const Result rendered = run(render_tool + " --ct " + dir / "box.mha" + " --size 9x7 --pixel 1 --threads 2 " +
                                    "--method " + method + " -o " + dir / "drr.tif" + " --preview " + dir / "drr.png");
        REQUIRE_MESSAGE(rendered.exit_code == 0, rendered.output);
        CHECK(rendered.output.find("ms per DRR") != std::string::npos);
        const drr::io::Image image = drr::io::read_tiff_image(dir / "drr.tif");
        REQUIRE(image.cols == 9);
        REQUIRE(image.rows == 7);
        // The central ray runs along z through the middle of the box.
        const double tolerance = method == "siddon" ? 1e-6 : 1e-3;
        CHECK(image.pixels[3 * 9 + 4] == doctest::Approx(0.02 * 32.0).epsilon(tolerance));
        CHECK(fs::file_size(dir / "drr.png") > 50);
    }
}

TEST_CASE("drr-render --units mu and --mu-water change the values as the formula says") {
    Workdir dir;
    REQUIRE(run(phantom_tool + " --kind box --dims 16,16,16 --spacing 1,1,1 --box-lo 4,4,4 --box-hi 11,11,11 "
                               "--value 0.05 --background 0 --type float -o " + dir / "mu.mha").exit_code == 0);
    REQUIRE(run(render_tool + " --ct " + dir / "mu.mha" + " --units mu --size 3x3 --pixel 0.5 -o " + dir / "a.tif")
                .exit_code == 0);
    CHECK(drr::io::read_tiff_image(dir / "a.tif").pixels[4] == doctest::Approx(0.05 * 8.0).epsilon(1e-6));

    REQUIRE(run(phantom_tool + " --kind box --dims 16,16,16 --spacing 1,1,1 --box-lo 4,4,4 --box-hi 11,11,11 "
                               "--value 1000 --background -1000 -o " + dir / "hu.mha").exit_code == 0);
    REQUIRE(run(render_tool + " --ct " + dir / "hu.mha" + " --mu-water 0.03 --size 3x3 --pixel 0.5 -o " +
                dir / "b.tif").exit_code == 0);
    // HU 1000 is twice water: mu = 0.03 * 2 per mm over 8 mm.
    CHECK(drr::io::read_tiff_image(dir / "b.tif").pixels[4] == doctest::Approx(0.06 * 8.0).epsilon(1e-6));
}

TEST_CASE("The tools refuse bad input with a message and a non-zero exit") {
    Workdir dir;
    const Result missing = run(render_tool + " --ct " + dir / "nothing.mha" + " -o " + dir / "x.tif");
    CHECK(missing.exit_code != 0);
    CHECK(missing.output.find("nothing.mha") != std::string::npos);

    { std::ofstream(dir / "bad.mha") << "NDims = 2\nDimSize = 4 4\nElementType = MET_SHORT\nElementDataFile = LOCAL\n"; }
    const Result bad = run(render_tool + " --ct " + dir / "bad.mha" + " -o " + dir / "x.tif");
    CHECK(bad.exit_code != 0);
    CHECK(bad.output.find("bad.mha") != std::string::npos);
    CHECK(bad.output.find("NDims") != std::string::npos);

    REQUIRE(run(phantom_tool + " --kind box --dims 8,8,8 --spacing 1,1,1 --box-lo 2,2,2 --box-hi 5,5,5 -o " +
                dir / "ok.mha").exit_code == 0);
    const std::string base = render_tool + " --ct " + dir / "ok.mha" + " -o " + dir / "x.tif";
    const Result size = run(base + " --size 0x5");
    CHECK(size.exit_code != 0);
    CHECK(size.output.find("--size") != std::string::npos);
    const Result pose = run(base + " --pose 1,2");
    CHECK(pose.exit_code != 0);
    CHECK(pose.output.find("--pose") != std::string::npos);
    const Result method = run(base + " --method fast");
    CHECK(method.exit_code != 0);
    CHECK(method.output.find("fast") != std::string::npos);
    const Result geometry = run(base + " --sad -5");
    CHECK(geometry.exit_code != 0);
    CHECK(geometry.output.find("DRR_ERR_ARGUMENT") != std::string::npos);
    const Result kind = run(phantom_tool + " --kind sphere -o " + dir / "y.mha");
    CHECK(kind.exit_code != 0);
    CHECK(kind.output.find("--kind") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "x.tif"));
}

TEST_CASE("Every tool answers --help") {
    for (const std::string &tool : {phantom_tool, render_tool, bench_tool}) {
        const Result help = run(tool + " --help");
        CHECK(help.exit_code == 0);
        CHECK(help.output.find("--") != std::string::npos);
    }
}

TEST_CASE("drr-bench prints its table on a small case") {
    Workdir dir;
    REQUIRE(run(phantom_tool + " --kind torso --dims 48,48,48 --spacing 8,8,8 -o " + dir / "t.mha").exit_code == 0);
    const Result bench = run(bench_tool + " --ct " + dir / "t.mha" + " --size 32x32 --views 2 --repeats 2 --threads 1,2");
    REQUIRE_MESSAGE(bench.exit_code == 0, bench.output);
    CHECK(bench.output.find("| siddon | 2 |") != std::string::npos);
    CHECK(bench.output.find("| trilinear | 1 |") != std::string::npos);
}
