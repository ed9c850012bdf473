// SPDX-License-Identifier: Apache-2.0
// The command-line tools end to end: a box phantom written by drr-phantom, rendered by
// drr-render, its TIFF read back with libtiff and checked against the closed form; the light-field
// tools (drr-slab, drr-render --method lightfield, drr-sweep) on a small scene file.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli_support.hpp"
#include "dicom_support.hpp"
#include "drr/drr.h"
#include "io/metaimage.hpp"
#include "io/tiff.hpp"

namespace fs = std::filesystem;
using namespace drr::test;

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

TEST_CASE("drr-render --ct SERIES_FOLDER: a DICOM series renders as the same CT in MetaImage, bit for bit") {
    Workdir dir;
    // An asymmetric CT (soft tissue with a bone block off-centre), as MetaImage and as DICOM slices.
    drr::ct::Volume ct;
    ct.dims = {24, 20, 16};
    ct.spacing_mm = {2.0, 1.5, 2.5};
    ct.origin_mm = {-23.0, -14.25, -18.75};
    ct.i16.assign(ct.voxel_count(), -1000);
    for (int k = 2; k < 14; ++k)
        for (int j = 3; j < 17; ++j)
            for (int i = 2; i < 22; ++i)
                ct.i16[(std::size_t(k) * 20 + j) * 24 + i] = int16_t(i > 15 && j < 8 ? 900 : 20 + (i * 7 + k) % 30);
    drr::io::write_metaimage(dir / "ct.mha", ct, true);
    fs::create_directories(dir / "series");
    for (int k = 0; k < 16; ++k)
        REQUIRE(
            drr::test::write_dicom_slice(dir / ("series/CT." + std::to_string(15 - k)), drr::test::ct_slice(ct, k)));
    // The series says HFS (dicom_support.hpp); the MetaImage file says nothing, so it is told.
    for (const std::string &ct_path : {dir / "ct.mha", dir / "series"}) {
        const std::string setup = ct_path == dir / "ct.mha" ? " --patient-setup HFS" : "";
        const Result rendered = run(render_tool + " --ct " + ct_path + setup +
                                    " --size 40x32 --pixel 1.5 --gantry 30 -o " + ct_path + ".tif");
        REQUIRE_MESSAGE(rendered.exit_code == 0, rendered.output);
    }
    const drr::io::Image from_mha = drr::io::read_tiff_image(dir / "ct.mha.tif");
    const drr::io::Image from_dicom = drr::io::read_tiff_image(dir / "series.tif");
    REQUIRE(from_dicom.pixels.size() == from_mha.pixels.size());
    CHECK(*std::max_element(from_mha.pixels.begin(), from_mha.pixels.end()) > 0.5f);
    CHECK(from_dicom.pixels == from_mha.pixels);
    // A DICOM series holds HU: --units mu is refused, naming the folder.
    const Result mu = run(render_tool + " --ct " + dir / "series" + " --units mu -o " + dir / "mu.tif");
    CHECK(mu.exit_code != 0);
    CHECK(mu.output.find("DICOM CT series holds HU") != std::string::npos);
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
    for (const std::string &tool :
         {phantom_tool, render_tool, bench_tool, slab_tool, sweep_tool, register_tool, register_bench_tool}) {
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

// --- The light-field tools ---

namespace {

bool mentions(const Result &result, const std::string &text) { return result.output.find(text) != std::string::npos; }

std::string file_bytes(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    REQUIRE_MESSAGE(in.good(), path, ": cannot open");
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Byte-for-byte equality of two files (a bool, so that a failure does not print megabytes).
bool same_file_bytes(const std::string &a, const std::string &b) { return file_bytes(a) == file_bytes(b); }

void write_file(const std::string &path, const std::string &bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << bytes;
    out.close();
    REQUIRE_MESSAGE(out.good(), path, ": cannot write");
}

// A copy of file `from` with bit 6 of byte `at` flipped.
void write_flipped(const std::string &from, const std::string &to, std::uint64_t at) {
    std::string bytes = file_bytes(from);
    REQUIRE(at < bytes.size());
    bytes[at] = char(bytes[at] ^ 0x40);
    write_file(to, bytes);
}

// The groups of the first match of `pattern` in `text`; the test fails if there is none.
std::vector<std::string> captures(const std::string &text, const std::string &pattern) {
    std::smatch match;
    const bool found = std::regex_search(text, match, std::regex(pattern));
    REQUIRE_MESSAGE(found, "no match of ", pattern, " in:\n", text);
    std::vector<std::string> groups;
    for (std::size_t g = 1; g < match.size(); ++g) groups.push_back(match[g].str());
    return groups;
}

std::uint64_t whole(const std::string &digits) { return std::stoull(digits); }

std::vector<std::string> lines_of(const std::string &text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
}

std::vector<std::string> split_on(const std::string &text, char separator) {
    std::vector<std::string> parts;
    std::istringstream in(text);
    for (std::string part; std::getline(in, part, separator);) parts.push_back(part);
    return parts;
}

std::string trimmed(const std::string &text) {
    const std::size_t first = text.find_first_not_of(' '), last = text.find_last_not_of(' ');
    return first == std::string::npos ? std::string() : text.substr(first, last - first + 1);
}

using Pose = std::array<double, 6>;  // rx, ry, rz (degrees), tx, ty, tz (mm), as --pose takes it

std::string pose_text(const Pose &pose) {
    std::ostringstream out;
    for (std::size_t k = 0; k < pose.size(); ++k) out << (k == 0 ? "" : ",") << pose[k];
    return out.str();
}

double rmse(const std::vector<float> &a, const std::vector<float> &b) {
    REQUIRE(a.size() == b.size());
    double squared = 0.0;
    for (std::size_t p = 0; p < a.size(); ++p) squared += (double(a[p]) - double(b[p])) * (double(a[p]) - double(b[p]));
    return std::sqrt(squared / double(a.size()));
}

double range_of(const std::vector<float> &image) {
    const auto [lo, hi] = std::minmax_element(image.begin(), image.end());
    return double(*hi) - double(*lo);
}

// A gantry view of 64 x 48 pixels of 6.25 mm at `gantry_deg`.
std::string gantry_view(int gantry_deg) {
    return R"({"gantry_deg": )" + std::to_string(gantry_deg) +
           R"(, "sad_mm": 1000, "sid_mm": 1500, "cols": 64, "rows": 48, "pixel_mm": 6.25})";
}
const std::string ap_view = gantry_view(0);

// The AP view written out as explicit vectors, `key` (if given) with `value` (JSON) instead.
std::string explicit_view(const std::string &key, const std::string &value) {
    const std::vector<std::pair<std::string, std::string>> keys = {{"source_mm", "[0, 0, 1000]"},
                                                                   {"detector_center_mm", "[0, 0, -500]"},
                                                                   {"detector_u", "[1, 0, 0]"},
                                                                   {"detector_v", "[0, -1, 0]"},
                                                                   {"pixel_mm", "[6.25, 6.25]"},
                                                                   {"cols", "64"},
                                                                   {"rows", "48"}};
    std::string text;
    for (const auto &[name, default_value] : keys)
        text += (text.empty() ? "{\"" : ", \"") + name + "\": " + (name == key ? value : default_value);
    return text + "}";
}

// The light-field scene of these tests, in a work directory: a 64^3 torso phantom of 6 mm voxels
// (drr-phantom writes it in some 40 ms; the built-in 256^3 phantom costs half a second per tool
// run), one AP view of 64 x 48 pixels of 6.25 mm, the default search space (+-5 degrees, +-10 mm)
// and a coarse u16 slab: 20 mm focal and 6 mm image sampling, 15 x 15 x 56 x 45 samples (1.1 MiB),
// built in a tenth of a second. One thread: where other tests keep the cores busy, OpenMP's
// spin-waiting makes each of a build's 225 parallel slice renders cost milliseconds (a case of
// some 20 tool runs took 3 s under ctest -j2 with 2 threads); the thread count has its own case.
struct LightFieldScene {
    Workdir dir;
    std::string scene;

    LightFieldScene() {
        const Result made = run(phantom_tool + " --kind torso --dims 64,64,64 --spacing 6,6,6 -o " + dir / "ct.mha");
        REQUIRE_MESSAGE(made.exit_code == 0, made.output);
        scene = write_scene("scene.json");
    }

    // A scene file in the work directory: `view`, and `slab_extra` added to the slab section. The
    // CT's path is relative: a scene file's paths start in its own directory.
    std::string write_scene(const std::string &name, const std::string &slab_extra = "",
                            const std::string &view = ap_view) const {
        write_file(dir / name, R"({"ct": {"file": "ct.mha"}, "views": [)" + view +
                                   R"(], "slab": {"focal_mm": 20, "image_mm": 6, "value_type": "u16")" +
                                   slab_extra + R"(}, "threads": 1})");
        return dir / name;
    }

    // drr-slab on the scene with `options`, writing `name`: its path.
    std::string build(const std::string &name, const std::string &options = "") const {
        const Result built = run(slab_tool + " --scene " + scene + " " + options + " --out " + dir / name);
        REQUIRE_MESSAGE(built.exit_code == 0, built.output);
        REQUIRE(fs::exists(dir / name));
        return dir / name;
    }

    // drr-render of scene file `scene_file` at `pose` with `options` into `name`.
    Result render(const std::string &scene_file, const std::string &options, const Pose &pose,
                  const std::string &name) const {
        return run(render_tool + " --scene " + scene_file + " " + options + " --pose " + pose_text(pose) + " -o " +
                   dir / name);
    }

    // The same, which must succeed: the image.
    drr::io::Image image(const std::string &scene_file, const std::string &options, const Pose &pose) const {
        const Result rendered = render(scene_file, options, pose, "image.tif");
        REQUIRE_MESSAGE(rendered.exit_code == 0, rendered.output);
        drr::io::Image image = drr::io::read_tiff_image(dir / "image.tif");
        REQUIRE(image.cols == 64);
        REQUIRE(image.rows == 48);
        return image;
    }
};

}  // namespace

// max(0, 1 + NaN / 1000) is 0: a NaN voxel read as HU would silently become air.
TEST_CASE("drr-render refuses a float CT with a NaN or infinite voxel, naming the file and the voxel") {
    Workdir dir;
    drr::ct::Volume ct;
    ct.dims = {8, 8, 8};
    ct.kind = drr::ct::VoxelKind::f32;
    ct.f32.assign(ct.voxel_count(), 0.5f);  // not whole numbers: read as HU they become mu, not int16
    ct.f32[3 + 8 * (4 + 8 * 5)] = std::nanf("");
    drr::io::write_metaimage(dir / "nan.mha", ct, false);
    ct.f32[7] = INFINITY;
    ct.f32[8 * 8 * 8 - 1] = -INFINITY;
    drr::io::write_metaimage(dir / "inf.mha", ct, false);
    const std::string options = " --size 4x4 --pixel 1 -o " + dir / "x.tif";

    const Result nan_hu = run(render_tool + " --ct " + dir / "nan.mha" + " --units hu" + options);
    CHECK(nan_hu.exit_code != 0);
    CHECK_MESSAGE(
        mentions(nan_hu, "nan.mha: 1 voxel is not finite (NaN or infinity), the first at index 355, voxel (3, 4, 5)"),
        nan_hu.output);
    const Result inf_mu = run(render_tool + " --ct " + dir / "inf.mha" + " --units mu" + options);
    CHECK(inf_mu.exit_code != 0);
    CHECK_MESSAGE(
        mentions(inf_mu, "inf.mha: 3 voxels are not finite (NaN or infinity), the first at index 7, voxel (7, 0, 0)"),
        inf_mu.output);
    CHECK_FALSE(fs::exists(dir / "x.tif"));
    // The same CT without them renders.
    ct.f32.assign(ct.voxel_count(), 0.5f);
    drr::io::write_metaimage(dir / "finite.mha", ct, false);
    const Result finite = run(render_tool + " --ct " + dir / "finite.mha" + " --units hu" + options);
    CHECK_MESSAGE(finite.exit_code == 0, finite.output);
    CHECK(fs::exists(dir / "x.tif"));
}

TEST_CASE("drr-slab --plan prints the slab and context sizes, and --max-bytes below the slab exits 2") {
    LightFieldScene lf;
    const std::string plan_command = slab_tool + " --scene " + lf.scene + " --plan";
    const Result plan = run(plan_command);
    REQUIRE_MESSAGE(plan.exit_code == 0, plan.output);
    const std::vector<std::string> slab = captures(
        plan.output,
        R"(view 0: slab (\d+) x (\d+) focal x (\d+) x (\d+) image samples \(20\.00 / 6\.00 mm\), u16: (\d+) bytes)");
    const std::uint64_t samples = whole(slab[0]) * whole(slab[1]) * whole(slab[2]) * whole(slab[3]);
    const std::uint64_t slab_bytes = whole(slab[4]);
    CHECK(samples > 0);
    CHECK(slab_bytes > 2 * samples);  // a header, then two bytes a sample
    const std::vector<std::string> context = captures(
        plan.output,
        R"(controller context: (\d+) bytes with borrowed slabs, (\d+) bytes \([0-9.]+ MiB\) with slabs loaded)");
    CHECK(whole(context[0]) > 0);
    CHECK(whole(context[1]) >= whole(context[0]) + slab_bytes);  // room for the slab it loads
    CHECK_FALSE(fs::exists(lf.dir / "slab-view0.slab"));           // --plan builds nothing

    // The planned size is the file's.
    CHECK(fs::file_size(lf.build("built.slab")) == slab_bytes);

    // --max-bytes is the largest file allowed.
    const Result over = run(plan_command + " --max-bytes " + std::to_string(slab_bytes - 1));
    CHECK(over.exit_code == 2);
    CHECK(mentions(over, "--max-bytes"));
    const Result exact = run(plan_command + " --max-bytes " + std::to_string(slab_bytes));
    CHECK_MESSAGE(exact.exit_code == 0, exact.output);
    const Result large = run(plan_command + " --max-bytes 1GiB");
    CHECK_MESSAGE(large.exit_code == 0, large.output);
    // Building, too, stops before anything is written.
    const Result refused = run(slab_tool + " --scene " + lf.scene + " --max-bytes 1MiB --out " + lf.dir / "big.slab");
    CHECK(refused.exit_code == 2);
    CHECK(mentions(refused, "--max-bytes"));
    CHECK_FALSE(fs::exists(lf.dir / "big.slab"));
    CHECK_FALSE(fs::exists(lf.dir / "big.slab.part"));
    const Result nonsense = run(plan_command + " --max-bytes lots");
    CHECK(nonsense.exit_code != 0);
    CHECK(mentions(nonsense, "lots"));
}

TEST_CASE("drr-slab writes the same bytes for 1 and 2 threads, and merged shards give those bytes again") {
    LightFieldScene lf;
    const std::string one = lf.build("one.slab", "--threads 1");
    const std::string two = lf.build("two.slab", "--threads 2");
    CHECK(fs::file_size(one) > 1024);
    CHECK(same_file_bytes(one, two));

    std::vector<std::string> shards;
    for (int k = 0; k < 3; ++k) {
        const Result built = run(slab_tool + " --scene " + lf.scene + " --shard " + std::to_string(k) + "/3 --out " +
                                 lf.dir / "sharded.slab");
        REQUIRE_MESSAGE(built.exit_code == 0, built.output);
        shards.push_back(lf.dir / ("sharded.slab.shard" + std::to_string(k) + "of3"));
        REQUIRE(fs::exists(shards.back()));
    }
    CHECK_FALSE(fs::exists(lf.dir / "sharded.slab"));
    // A shard is a slab file of its own, of float32 samples (the merge makes the u16 scale).
    const Result shard_info = run(slab_tool + " --info " + shards[1]);
    REQUIRE_MESSAGE(shard_info.exit_code == 0, shard_info.output);
    CHECK(std::regex_search(shard_info.output, std::regex(R"(shard\s+1 of 3)")));
    CHECK(std::regex_search(shard_info.output, std::regex(R"(value type\s+u16 .*this shard holds float32)")));

    const std::string merge = slab_tool + " --scene " + lf.scene + " --merge --out ";
    const auto merged = [&](const std::string &name, const std::vector<std::size_t> &which) {
        std::string command = merge + lf.dir / name;
        for (std::size_t k : which) command += " " + shards[k];
        return run(command);
    };
    // A merge has no CT to measure on; --measure then records what the direct build recorded.
    const auto measured = [&](const std::string &name) {
        const Result measuring = run(slab_tool + " --scene " + lf.scene + " --measure " + lf.dir / name);
        REQUIRE_MESSAGE(measuring.exit_code == 0, measuring.output);
        return lf.dir / name;
    };
    const Result in_order = merged("merged.slab", {0, 1, 2});
    REQUIRE_MESSAGE(in_order.exit_code == 0, in_order.output);
    CHECK_MESSAGE(mentions(in_order, "not measured yet: drr-slab --scene SCENE --measure"), in_order.output);
    CHECK_FALSE(same_file_bytes(lf.dir / "merged.slab", one));
    CHECK(same_file_bytes(measured("merged.slab"), one));
    const Result out_of_order = merged("shuffled.slab", {2, 0, 1});
    REQUIRE_MESSAGE(out_of_order.exit_code == 0, out_of_order.output);
    CHECK(same_file_bytes(measured("shuffled.slab"), one));

    const Result missing = merged("missing.slab", {0, 2});
    CHECK(missing.exit_code != 0);
    CHECK_MESSAGE(mentions(missing, "2 of 3 shards"), missing.output);
    CHECK_FALSE(fs::exists(lf.dir / "missing.slab"));
    const Result twice = merged("twice.slab", {0, 1, 1, 2});
    CHECK(twice.exit_code != 0);
    CHECK_MESSAGE(mentions(twice, "shard 1 given twice"), twice.output);
    CHECK_FALSE(fs::exists(lf.dir / "twice.slab"));
    const Result whole_slab = run(merge + lf.dir / "mixed.slab" + " " + shards[0] + " " + one);
    CHECK(whole_slab.exit_code != 0);
    CHECK_MESSAGE(mentions(whole_slab, "a whole slab, not a shard"), whole_slab.output);
    CHECK_FALSE(fs::exists(lf.dir / "mixed.slab"));
}

TEST_CASE("drr-slab --info prints the header, and names the status of a file that is no usable slab") {
    LightFieldScene lf;
    const Result plan = run(slab_tool + " --scene " + lf.scene + " --plan");
    REQUIRE_MESSAGE(plan.exit_code == 0, plan.output);
    const std::vector<std::string> counts =
        captures(plan.output, R"(view 0: slab (\d+) x (\d+) focal x (\d+) x (\d+) image samples)");
    const std::string slab = lf.build("view0.slab");

    const Result info = run(slab_tool + " --info " + slab);
    REQUIRE_MESSAGE(info.exit_code == 0, info.output);
    CHECK(std::regex_search(info.output, std::regex(R"(value type\s+u16 \(scale)")));
    CHECK(std::regex_search(info.output, std::regex(R"(shard\s+0 of 1\n)")));
    CHECK(std::regex_search(info.output, std::regex(R"(sampling\s+focal plane 20\.0000 mm, image plane 6\.0000 mm)")));
    // The sample counts are the plan's, the payload two bytes a sample, the file the size it is.
    const char *const axes[] = {"u", "v", "s", "t"};
    std::uint64_t samples = 1;
    for (int a = 0; a < 4; ++a) {
        CAPTURE(axes[a]);
        const std::string pattern = std::string(axes[a]) + R"( axis\s+(\d+) samples from)";
        CHECK(captures(info.output, pattern)[0] == counts[std::size_t(a)]);
        samples *= whole(counts[std::size_t(a)]);
    }
    const std::vector<std::string> payload =
        captures(info.output, R"(payload\s+(\d+) bytes \([0-9.]+ MiB\), (\d+) samples)");
    CHECK(whole(payload[1]) == samples);
    CHECK(whole(payload[0]) == 2 * samples);
    const std::uint64_t file = whole(captures(info.output, R"(\nfile\s+(\d+) bytes)")[0]);
    CHECK(file == fs::file_size(slab));
    const std::uint64_t header = file - whole(payload[0]);

    // A TIFF is no slab at all.
    REQUIRE(lf.render(lf.scene, "--method siddon", Pose{}, "image.tif").exit_code == 0);
    const Result tiff = run(slab_tool + " --info " + lf.dir / "image.tif");
    CHECK(tiff.exit_code != 0);
    CHECK_MESSAGE(mentions(tiff, "DRR_ERR_FORMAT"), tiff.output);
    CHECK(mentions(tiff, "image.tif"));
    // One header byte changed is corrupt.
    write_flipped(slab, lf.dir / "header.slab", header / 3);
    const Result corrupt = run(slab_tool + " --info " + lf.dir / "header.slab");
    CHECK(corrupt.exit_code != 0);
    CHECK_MESSAGE(mentions(corrupt, "DRR_ERR_CHECKSUM"), corrupt.output);
    // A file cut inside the header is short.
    write_file(lf.dir / "short.slab", file_bytes(slab).substr(0, std::size_t(header / 2)));
    const Result cut = run(slab_tool + " --info " + lf.dir / "short.slab");
    CHECK(cut.exit_code != 0);
    CHECK_MESSAGE(mentions(cut, "DRR_ERR_TRUNCATED"), cut.output);
}

namespace {

// The accuracy record of a slab file, read through drr.h.
drr_slab_accuracy accuracy_of(const std::string &slab) {
    const std::string bytes = file_bytes(slab);
    drr_slab_accuracy accuracy{};
    accuracy.struct_size = sizeof accuracy;
    REQUIRE(drr_slab_read_accuracy(bytes.data(), bytes.size(), &accuracy) == DRR_OK);
    return accuracy;
}

}  // namespace

// The record must hold what the light field's images and Siddon's are: the test renders the
// poses drr-slab measures with 13 of them (the search space's centre, then each of its 12 faces'
// centres: rx low, rx high, ry low, ...) through drr-render and computes the figures itself.
TEST_CASE("drr-slab measures the slab it built against Siddon on the scene's CT and records it in the header") {
    LightFieldScene lf;
    const std::string slab = lf.build("view0.slab", "--check-poses 13");
    const drr_slab_accuracy a = accuracy_of(slab);
    REQUIRE(a.poses == 13);
    CHECK(a.reference_method == DRR_METHOD_SIDDON);
    CHECK(a.target_psnr_db == 0.0);
    const double bounds[6] = {5, 5, 5, 10, 10, 10};  // the scene's search space, +-
    std::vector<double> psnr, errors;
    double largest = 0.0;
    for (int p = 0; p < 13; ++p) {
        Pose pose{};
        if (p > 0) pose[std::size_t((p - 1) / 2)] = (p % 2 ? -1.0 : 1.0) * bounds[(p - 1) / 2];
        CAPTURE(pose_text(pose));
        const std::vector<float> light = lf.image(lf.scene, "--method lightfield --slab " + slab, pose).pixels;
        const std::vector<float> exact = lf.image(lf.scene, "--method siddon", pose).pixels;
        errors.push_back(rmse(light, exact));
        psnr.push_back(20.0 * std::log10(range_of(exact) / errors.back()));
        for (std::size_t i = 0; i < light.size(); ++i) largest = std::max(largest, std::abs(double(light[i]) - exact[i]));
    }
    std::vector<double> sorted_psnr = psnr, sorted_errors = errors;
    std::sort(sorted_psnr.begin(), sorted_psnr.end());
    std::sort(sorted_errors.begin(), sorted_errors.end());
    CHECK(a.psnr_median_db == doctest::Approx(sorted_psnr[6]).epsilon(1e-9));
    CHECK(a.psnr_worst_db == doctest::Approx(sorted_psnr[0]).epsilon(1e-9));
    CHECK(a.rmse_median == doctest::Approx(sorted_errors[6]).epsilon(1e-9));
    CHECK(a.rmse_worst == doctest::Approx(sorted_errors[12]).epsilon(1e-9));
    CHECK(a.max_abs_error == doctest::Approx(largest).epsilon(1e-9));
    CHECK(a.psnr_worst_db < a.psnr_median_db);  // the poses differ: not one image measured 13 times
    // The classes partition the pixels; the largest errors of a coarse slab lie on edges.
    CHECK(a.area_bone_edge + a.area_skin_edge + a.area_elsewhere == doctest::Approx(1.0));
    CHECK(a.top_bone_edge + a.top_skin_edge + a.top_elsewhere == doctest::Approx(1.0));
    CHECK(a.top_bone_edge + a.top_skin_edge > a.area_bone_edge + a.area_skin_edge);

    // --info prints the record; the build printed the same, with the note below 45 dB.
    const Result info = run(slab_tool + " --info " + slab);
    REQUIRE_MESSAGE(info.exit_code == 0, info.output);
    CHECK_MESSAGE(std::regex_search(info.output, std::regex(R"(accuracy\s+13 poses .* against Siddon)")), info.output);
    const std::vector<std::string> printed =
        captures(info.output, R"(PSNR median ([0-9.]+) dB, worst ([0-9.]+) dB)");
    CHECK(std::stod(printed[0]) == doctest::Approx(a.psnr_median_db).epsilon(0.002));
    CHECK(std::stod(printed[1]) == doctest::Approx(a.psnr_worst_db).epsilon(0.002));
    const Result again = run(slab_tool + " --scene " + lf.scene + " --check-poses 13 --out " + lf.dir / "again.slab");
    REQUIRE_MESSAGE(again.exit_code == 0, again.output);
    CHECK(mentions(again, "view 0 measured on the scene's CT"));
    CHECK(mentions(again, printed[0]));
    CHECK(mentions(again, "note: view 0's median PSNR") == (a.psnr_median_db < 45.0));

    // --check-poses 0 records nothing, and --measure records it afterwards, in place.
    const std::string unmeasured = lf.build("unmeasured.slab", "--check-poses 0");
    CHECK(accuracy_of(unmeasured).poses == 0);
    CHECK(mentions(run(slab_tool + " --info " + unmeasured), "not measured"));
    const Result measuring =
        run(slab_tool + " --scene " + lf.scene + " --check-poses 13 --measure " + unmeasured);
    REQUIRE_MESSAGE(measuring.exit_code == 0, measuring.output);
    CHECK(same_file_bytes(unmeasured, slab));
    // A slab for another view is refused by --measure, naming the mismatch.
    const std::string lateral = lf.write_scene("lateral.json", "", gantry_view(90));
    const Result other = run(slab_tool + " --scene " + lateral + " --measure " + slab);
    CHECK(other.exit_code != 0);
    CHECK_MESSAGE(mentions(other, "DRR_ERR_MISMATCH"), other.output);
    // A byte of the record changed is a corrupt header.
    write_flipped(slab, lf.dir / "record.slab", 700);
    const Result corrupt = run(slab_tool + " --info " + lf.dir / "record.slab");
    CHECK(corrupt.exit_code != 0);
    CHECK_MESSAGE(mentions(corrupt, "DRR_ERR_CHECKSUM"), corrupt.output);
}

// The planner's choice is checked against builds of the test's own: the spacing one step coarser
// on the image plane misses the target, as the planner said.
TEST_CASE("drr-slab with a slab target chooses spacings that meet it on the scene's CT, or exits 2 naming the best") {
    LightFieldScene lf;
    const std::string scene = lf.write_scene("target.json", R"(, "target_psnr_db": 40)");
    const Result built = run(slab_tool + " --scene " + scene + " --check-poses 13 --out " + lf.dir / "target.slab");
    REQUIRE_MESSAGE(built.exit_code == 0, built.output);
    const std::vector<std::string> chosen =
        captures(built.output, R"(view 0: chosen focal ([0-9.]+) / image ([0-9.]+) mm, [0-9.]+ MiB: median ([0-9.]+) dB)");
    const drr_slab_info info = [&] {
        const std::string bytes = file_bytes(lf.dir / "target.slab");
        drr_slab_info out;
        REQUIRE(drr_slab_read_header(bytes.data(), bytes.size(), &out) == DRR_OK);
        return out;
    }();
    CHECK(info.focal_mm == std::stod(chosen[0]));
    CHECK(info.image_mm == std::stod(chosen[1]));
    CHECK(info.image_mm != 6.0);  // not the scene's own spacing: the target replaced it
    const drr_slab_accuracy a = accuracy_of(lf.dir / "target.slab");
    CHECK(a.target_psnr_db == 40.0);
    CHECK(a.psnr_median_db >= 40.0);
    // The prediction is a measurement of the same poses: the build measures what the pilot said.
    CHECK(std::stod(chosen[2]) == doctest::Approx(a.psnr_median_db).epsilon(0.002));
    CHECK(mentions(run(slab_tool + " --info " + lf.dir / "target.slab"), "target           median PSNR >= 40.0 dB"));

    // One image spacing coarser (the planner's list), at the same focal spacing, misses it.
    const double spacings[] = {2, 1.5, 1.2, 1, 0.85, 0.75, 0.6, 0.5, 0.4, 0.3};
    const double *at = std::find(std::begin(spacings), std::end(spacings), info.image_mm);
    REQUIRE(at != std::end(spacings));
    REQUIRE_MESSAGE(at != std::begin(spacings), "the coarsest spacing met the target: the check below would not run");
    {
        std::string text = file_bytes(lf.scene);
        const std::string from = R"("focal_mm": 20, "image_mm": 6)";
        const std::size_t where = text.find(from);
        REQUIRE(where != std::string::npos);
        std::ostringstream spacing;
        spacing << R"("focal_mm": )" << info.focal_mm << R"(, "image_mm": )" << *(at - 1);
        write_file(lf.dir / "coarser.json", text.replace(where, from.size(), spacing.str()));
        const Result coarser = run(slab_tool + " --scene " + lf.dir / "coarser.json" + " --check-poses 13 --out " +
                                   lf.dir / "coarser.slab");
        REQUIRE_MESSAGE(coarser.exit_code == 0, coarser.output);
        CHECK(accuracy_of(lf.dir / "coarser.slab").psnr_median_db < 40.0);
    }

    // Beyond what the bytes allow: exit 2, the best reachable named, nothing written.
    const std::string high = lf.write_scene("high.json", R"(, "target_psnr_db": 70)");
    const Result refused =
        run(slab_tool + " --scene " + high + " --check-poses 13 --max-bytes 10MiB --out " + lf.dir / "high.slab");
    CHECK(refused.exit_code == 2);
    CHECK_MESSAGE(mentions(refused, "view 0 cannot reach median PSNR >= 70.0 dB within 10.0 MiB"), refused.output);
    CHECK_MESSAGE(mentions(refused, "best reachable: focal"), refused.output);
    CHECK_FALSE(fs::exists(lf.dir / "high.slab"));
    const Result tiny =
        run(slab_tool + " --scene " + high + " --check-poses 13 --max-bytes 100KiB --out " + lf.dir / "high.slab");
    CHECK(tiny.exit_code == 2);
    CHECK_MESSAGE(mentions(tiny, "nothing fits; the smallest slab tried, focal 20 / image 2 mm"), tiny.output);
    // A target needs poses to measure at, and a sensible value.
    const Result no_poses = run(slab_tool + " --scene " + scene + " --check-poses 0 --plan");
    CHECK(no_poses.exit_code != 0);
    CHECK_MESSAGE(mentions(no_poses, "--check-poses"), no_poses.output);
    const Result negative = run(slab_tool + " --scene " + lf.write_scene("bad.json", R"(, "target_psnr_db": -3)") +
                                " --plan");
    CHECK(negative.exit_code != 0);
    CHECK_MESSAGE(mentions(negative, "slab.target_psnr_db"), negative.output);
}

// Least-squares fitted samples (slab.fit_supersample): the same bytes a slab, closer to Siddon at
// the poses drr-slab measures, the same file for any thread count, and the record says so.
TEST_CASE("drr-slab with slab.fit_supersample: a fitted slab of the same size, closer to Siddon, recorded") {
    LightFieldScene lf;
    const std::string point = lf.build("point.slab", "--check-poses 13");
    const std::string fitted_scene = lf.write_scene("fitted.json", R"(, "fit_supersample": 2)");
    const auto build = [&](const std::string &name, const std::string &threads) {
        const Result built = run(slab_tool + " --scene " + fitted_scene + " --check-poses 13 --threads " + threads +
                                 " --out " + lf.dir / name);
        REQUIRE_MESSAGE(built.exit_code == 0, built.output);
        return lf.dir / name;
    };
    const std::string fitted = build("fitted.slab", "1");
    CHECK(fs::file_size(fitted) == fs::file_size(point));
    CHECK(same_file_bytes(fitted, build("fitted2.slab", "2")));
    const drr_slab_accuracy a = accuracy_of(point), b = accuracy_of(fitted);
    CHECK(a.fit_supersample == 0);
    CHECK(b.fit_supersample == 2);
    CHECK(b.rmse_median < a.rmse_median);
    CHECK(b.psnr_median_db > a.psnr_median_db + 0.5);  // measured 29.3 -> 30.7 dB here
    CHECK(mentions(run(slab_tool + " --info " + fitted), "least-squares fitted to slices 2 times finer"));
    const Result bad = run(slab_tool + " --scene " + lf.write_scene("bad.json", R"(, "fit_supersample": 5)") + " --plan");
    CHECK(bad.exit_code != 0);
    CHECK_MESSAGE(mentions(bad, "slab.fit_supersample"), bad.output);
}

TEST_CASE("drr-render --method lightfield: close to Siddon in the search space, refusals named, loaded == borrowed") {
    LightFieldScene lf;
    const std::string slab_file = lf.build("view0.slab");
    const std::string light_field = "--method lightfield --slab " + slab_file;
    // Inside the search space (+-5 degrees, +-10 mm): a pose inside it and two of its corners.
    const Pose poses[] = {{2, -1, 3, 4, -5, 6}, {-4, 3, -2, -8, 7, -9}, {5, 5, -5, 10, -10, 10}};
    std::vector<float> borrowed;
    for (const Pose &pose : poses) {
        CAPTURE(pose_text(pose));
        const std::vector<float> light = lf.image(lf.scene, light_field, pose).pixels;
        const std::vector<float> exact = lf.image(lf.scene, "--method siddon", pose).pixels;
        Pose moved = pose;
        moved[3] += 6.0;  // the CT 6 mm along room x: its shadow one image sample (6 mm at the isocentre) over
        const std::vector<float> one_sample_off = lf.image(lf.scene, "--method siddon", moved).pixels;
        const double range = range_of(exact);
        CHECK(range > 1.0);  // a real image: up to some 4 line-integral units through the torso
        // The tolerance. A light-field pixel interpolates rays up to one sample apart (6 mm on the
        // image plane, 20 mm on the focal plane); what varies within a sample is blurred, and at
        // 6 mm the torso's edges (skin, ribs, lungs, spine) are not resolved. Linear interpolation
        // across an unresolved step of height H, at a uniformly random fraction of a sample, has an
        // RMS error of H / sqrt(6) = 0.41 H, where moving the step by a whole sample costs H; smooth
        // parts cost less. So the light field's RMSE against Siddon must stay under half of what a
        // one-sample misplacement of the CT costs in Siddon's own image (measured: 0.29 to 0.30 of
        // it): a light field that maps rays a sample off (ratio about 1 or more) fails. And it
        // must stay under 5 % of the image's range (measured 2.4 to 3.2 %; drr-sweep reports
        // 3.2 % at this sampling). The u16 values add at most half a unit of max / 65535.
        // The images are deterministic: the margins are for other compilers and CPUs, not noise.
        const double error = rmse(light, exact), misplaced = rmse(one_sample_off, exact);
        CHECK(misplaced > 0.05 * range);  // a one-sample shift is visible, so the bound means something
        CHECK(error < 0.5 * misplaced);
        CHECK(error < 0.05 * range);
        if (borrowed.empty()) borrowed = light;
    }

    // Without --out the slab goes to the scene's slab.file, next to the scene file (not the working
    // directory), and without --slab drr-render takes it from there.
    const Result default_out = run(slab_tool + " --scene " + lf.scene);
    REQUIRE_MESSAGE(default_out.exit_code == 0, default_out.output);
    CHECK(same_file_bytes(lf.dir / "slab-view0.slab", slab_file));
    const std::vector<float> from_scene = lf.image(lf.scene, "--method lightfield", poses[0]).pixels;
    REQUIRE(from_scene.size() == borrowed.size());
    CHECK(std::memcmp(from_scene.data(), borrowed.data(), borrowed.size() * sizeof(float)) == 0);

    // "loaded": true copies the slab into the context in chunks: the same image, bit for bit.
    const std::string loaded_scene = lf.write_scene("loaded.json", R"(, "loaded": true)");
    const std::vector<float> loaded = lf.image(loaded_scene, light_field, poses[0]).pixels;
    REQUIRE(loaded.size() == borrowed.size());
    CHECK(std::memcmp(loaded.data(), borrowed.data(), loaded.size() * sizeof(float)) == 0);

    // Far outside the search space the slab has no rays: the library's status, and no image.
    const Result far = lf.render(lf.scene, light_field, Pose{0, 0, 0, 300, 0, 0}, "far.tif");
    CHECK(far.exit_code != 0);
    CHECK_MESSAGE(mentions(far, "DRR_ERR_RANGE"), far.output);
    CHECK_FALSE(fs::exists(lf.dir / "far.tif"));
    // Siddon renders that pose: the range is the slab's, not the scene's.
    CHECK(lf.render(lf.scene, "--method siddon", Pose{0, 0, 0, 300, 0, 0}, "far.tif").exit_code == 0);

    // One payload byte changed (the file's last), borrowed or loaded: the checksum says so.
    write_flipped(slab_file, lf.dir / "corrupt.slab", fs::file_size(slab_file) - 1);
    for (const std::string &scene_file : {lf.scene, loaded_scene}) {
        CAPTURE(scene_file);
        const Result corrupt =
            lf.render(scene_file, "--method lightfield --slab " + lf.dir / "corrupt.slab", poses[0], "corrupt.tif");
        CHECK(corrupt.exit_code != 0);
        CHECK_MESSAGE(mentions(corrupt, "DRR_ERR_CHECKSUM"), corrupt.output);
        CHECK_FALSE(fs::exists(lf.dir / "corrupt.tif"));
    }

    // A sound slab of another view (gantry 10 degrees here) is refused as made for another scene.
    const std::string other_view = lf.write_scene("other.json", "", gantry_view(10));
    const Result mismatch = lf.render(other_view, light_field, poses[0], "other.tif");
    CHECK(mismatch.exit_code != 0);
    CHECK_MESSAGE(mentions(mismatch, "DRR_ERR_MISMATCH"), mismatch.output);
}

TEST_CASE("Scene files: an unknown key, a bad value type or a view without a key is refused, naming the key") {
    LightFieldScene lf;
    struct Bad {
        std::string name, text, key, problem = "";
    };
    const std::string good = file_bytes(lf.scene);
    const auto edited = [&](const std::string &from, const std::string &to) {
        std::string text = good;
        const std::size_t at = text.find(from);
        REQUIRE_MESSAGE(at != std::string::npos, from);
        return text.replace(at, from.size(), to);
    };
    // The scene with a second view, explicit, `key` set to `value`.
    const auto with_view = [&](const std::string &key, const std::string &value) {
        return edited(ap_view, ap_view + ", " + explicit_view(key, value));
    };
    std::string many_views = ap_view;  // one more than DRR_MAX_VIEWS
    for (int k = 1; k < 65; ++k) many_views += ", " + ap_view;
    const Bad bad_scenes[] = {
        {"unknown.json", edited(R"("threads": 1)", R"("threads": 1, "colour": "blue")"), "'colour'"},
        {"misspelt.json", edited(R"("focal_mm": 20)", R"("focal": 20)"), "'focal'"},
        {"type.json", edited(R"("value_type": "u16")", R"("value_type": "u8")"), "value_type"},
        {"view.json", edited(R"(, "rows": 48)", ""), "'rows'"},
        // Found by fuzzing: a huge integer wrapped to an int and passed as the detector size.
        {"huge.json", edited(R"("rows": 48)", R"("rows": 2222222222222222512)"), ".rows"},
        {"step.json", edited(R"("threads": 1)", R"("threads": 1, "trilinear_step_mm": -1)"), "trilinear_step_mm"},
        {"setup.json", edited(R"("file": "ct.mha")", R"("file": "ct.mha", "patient_setup": "HFDR")"),
         ".ct.patient_setup", "patient setup 'HFDR' is not supported"},
        {"setup_type.json", edited(R"("file": "ct.mha")", R"("file": "ct.mha", "patient_setup": 1)"),
         ".ct.patient_setup", "must be a string"},
        {"cut.json", good.substr(0, good.rfind('}')), "not valid JSON", "unexpected end of input"},
        {"text.json", "this is not a scene\n", "not valid JSON", "invalid literal"},
        {"overflow.json", edited(R"("threads": 1)", R"("threads": 1, "isocenter_ct_mm": [0, 1e999, 0])"),
         "not valid JSON", "number overflow parsing '1e999'"},
        {"zero.json", edited(R"("cols": 64)", R"("cols": 0)"), ".views[0].cols", "must be 1..16384"},
        {"string.json", edited(R"("cols": 64)", R"("cols": "8")"), ".views[0].cols", "must be an integer"},
        {"many.json", edited(ap_view, many_views), ".views", "must be an array of 1..64 views"},
        // An explicit view (the second) is checked as drr_set_view() checks it, with its tolerance of
        // 1e-6, when the file is read: not later, as a bare status naming neither file nor view.
        {"zero_u.json", with_view("detector_u", "[0, 0, 0]"), ".views[1].detector_u",
         "must be a unit vector (length 0, tolerance 1e-06)"},
        {"long_v.json", with_view("detector_v", "[0, -1.00001, 0]"), ".views[1].detector_v",
         "must be a unit vector (length 1.00001, tolerance 1e-06)"},
        {"skew.json", with_view("detector_v", "[0.6, -0.8, 0]"), ".views[1].detector_v",
         "not orthogonal to detector_u (dot product 0.6, tolerance 1e-06)"},
        {"parallel.json", with_view("detector_v", "[1, 0, 0]"), ".views[1].detector_v",
         "not orthogonal to detector_u (dot product 1, tolerance 1e-06)"},
        {"pitch.json", with_view("pixel_mm", "[6.25, 0]"), ".views[1].pixel_mm[1]", "must be > 0 mm"},
        {"negative.json", with_view("pixel_mm", "[-6.25, 6.25]"), ".views[1].pixel_mm[0]", "must be > 0 mm"},
        {"plane.json", with_view("source_mm", "[300, 0, -500]"), ".views[1].source_mm",
         "on the detector plane (0 mm from it, must be more than 0.0004 mm)"},
        {"far.json", with_view("source_mm", "[0, 0, 2e6]"), ".views[1].source_mm[2]", "must be within +-1e+06 mm"},
    };
    for (const Bad &bad : bad_scenes) {
        CAPTURE(bad.name);
        write_file(lf.dir / bad.name, bad.text);
        // Every tool reads the scene the same way, before anything else.
        for (const std::string &command :
             {slab_tool + " --plan --scene " + lf.dir / bad.name,
              render_tool + " --scene " + lf.dir / bad.name + " -o " + lf.dir / "x.tif",
              sweep_tool + " --poses 1 --repeats 1 --scene " + lf.dir / bad.name}) {
            CAPTURE(command);
            const Result refused = run(command);
            CHECK(refused.exit_code != 0);
            CHECK_MESSAGE(mentions(refused, bad.key), refused.output);
            CHECK_MESSAGE(mentions(refused, bad.name), refused.output);
            if (!bad.problem.empty()) CHECK_MESSAGE(mentions(refused, bad.problem), refused.output);
        }
    }
    CHECK(mentions(run(slab_tool + " --plan --scene " + lf.dir / "type.json"), "u8"));
    // Within the tolerance an explicit view passes, as drr_set_view() takes it.
    write_file(lf.dir / "near.json", with_view("detector_u", "[1.0000005, 0, 0]"));
    const Result near = run(slab_tool + " --plan --scene " + lf.dir / "near.json");
    CHECK_MESSAGE(near.exit_code == 0, near.output);
    CHECK_FALSE(fs::exists(lf.dir / "x.tif"));

    // A scene file is the whole geometry: drr-render's command line does not mix it with one.
    const std::string mixed_options[] = {"--gantry 90", "--size 8x8", "--ct " + lf.dir / "ct.mha"};
    for (const std::string &option : mixed_options) {
        CAPTURE(option);
        const Result mixed = run(render_tool + " --scene " + lf.scene + " " + option + " -o " + lf.dir / "x.tif");
        CHECK(mixed.exit_code != 0);
        CHECK_MESSAGE(mentions(mixed, option.substr(0, option.find(' '))), mixed.output);
        CHECK_MESSAGE(mentions(mixed, "excludes"), mixed.output);
    }
    CHECK_FALSE(fs::exists(lf.dir / "x.tif"));
}

// With the reference at the trilinear method's own step (the scene's CT: 6 mm voxels), trilinear
// is its own reference: exact (PSNR +inf), which a comparison of the wrong images would not give.
TEST_CASE("drr-sweep over several views and scenes: one CSV, a summary row per view, errors against a smooth reference") {
    LightFieldScene lf;
    const std::string two = lf.write_scene("two.json", "", ap_view + ", " + gantry_view(90));
    const Result sweep = run(sweep_tool + " --scene " + two + " --scene " + lf.scene +
                             " --views 0 --samplings 20/6 --types u16 --poses 2 --repeats 1 --reference-step 6 --csv " +
                             lf.dir / "all.csv" + " --svg " + lf.dir / "all.svg");
    REQUIRE_MESSAGE(sweep.exit_code == 0, sweep.output);
    const std::vector<std::string> csv = lines_of(file_bytes(lf.dir / "all.csv"));
    REQUIRE(csv.size() == 1 + 2 * 3);  // two scenes, view 0 each: Siddon, trilinear, light field
    const std::vector<std::string> columns = split_on(csv[0], ',');
    const auto column = [&](const std::string &name) {
        const auto at = std::find(columns.begin(), columns.end(), name);
        REQUIRE_MESSAGE(at != columns.end(), name, " not in ", csv[0]);
        return std::size_t(at - columns.begin());
    };
    for (std::size_t r = 1; r < csv.size(); ++r) {
        CAPTURE(csv[r]);
        const std::vector<std::string> cells = split_on(csv[r], ',');
        REQUIRE(cells.size() == columns.size());
        CHECK(cells[column("scene")] == (r <= 3 ? "two" : "scene"));
        CHECK(cells[column("view")] == "0");
        const std::string smooth = cells[column("ref_psnr_median_db")];
        if (cells[0] == "trilinear") CHECK(smooth == "inf");
        else CHECK(std::stod(smooth) > 10.0);  // finite, and a real image's
    }
    CHECK(mentions(sweep, "### Summary"));
    CHECK(std::regex_search(sweep.output, std::regex(R"(\| two \| 0 \| u16 20 / 6 \|)")));
    CHECK(std::regex_search(sweep.output, std::regex(R"(\| scene \| 0 \| u16 20 / 6 \|)")));
    CHECK(file_bytes(lf.dir / "all.svg").find("light field, two") != std::string::npos);
    // All views of the two-view scene; a view it does not have is refused by name.
    const Result all = run(sweep_tool + " --scene " + two + " --views all --samplings 20/6 --types u16 --poses 1 " +
                           "--repeats 1 --csv " + lf.dir / "views.csv");
    REQUIRE_MESSAGE(all.exit_code == 0, all.output);
    CHECK(lines_of(file_bytes(lf.dir / "views.csv")).size() == 1 + 2 * 3);
    const Result missing = run(sweep_tool + " --scene " + two + " --views 2 --poses 1 --repeats 1");
    CHECK(missing.exit_code != 0);
    CHECK_MESSAGE(mentions(missing, "'2' is not a view of two"), missing.output);
}

TEST_CASE("drr-sweep writes a CSV, an SVG plot and a Markdown table with one row per method and value type") {
    LightFieldScene lf;
    const Result sweep = run(sweep_tool + " --scene " + lf.scene + " --samplings 20/6 --types f32,u16 --poses 2 " +
                             "--repeats 1 --csv " + lf.dir / "sweep.csv" + " --svg " + lf.dir / "sweep.svg" +
                             " --markdown " + lf.dir / "sweep.md");
    REQUIRE_MESSAGE(sweep.exit_code == 0, sweep.output);
    const std::vector<std::vector<std::string>> expected = {
        {"siddon", "-"}, {"trilinear", "-"}, {"lightfield", "f32"}, {"lightfield", "u16"}};

    // CSV: a header, then one row per method and value type, each with the header's columns.
    const std::vector<std::string> csv = lines_of(file_bytes(lf.dir / "sweep.csv"));
    REQUIRE(csv.size() == expected.size() + 1);
    const std::vector<std::string> columns = split_on(csv[0], ',');
    CHECK(csv[0].rfind("method,value_type,focal_mm,image_mm,", 0) == 0);
    const auto column = [&](const std::string &name) {
        const auto at = std::find(columns.begin(), columns.end(), name);
        REQUIRE_MESSAGE(at != columns.end(), name, " not in ", csv[0]);
        return std::size_t(at - columns.begin());
    };
    const std::size_t relative = column("relative_rmse");
    for (std::size_t r = 0; r < expected.size(); ++r) {
        CAPTURE(csv[r + 1]);
        const std::vector<std::string> cells = split_on(csv[r + 1], ',');
        REQUIRE(cells.size() == columns.size());
        CHECK(cells[0] == expected[r][0]);
        CHECK(cells[1] == expected[r][1]);
        const double error = std::stod(cells[relative]);
        if (expected[r][0] == "siddon") {
            CHECK(error == 0.0);  // the reference
        } else {
            // Against Siddon at poses in the search space; the light field at this coarse sampling
            // (measured 3.2 %) as trilinear (2.1 %): well under a tenth of the image's range.
            CHECK(error > 0.0);
            CHECK(error < 0.1);
        }
        if (expected[r][0] == "lightfield") {
            CHECK(cells[column("focal_mm")] == "20");
            CHECK(cells[column("image_mm")] == "6");
        }
    }

    // SVG: a whole document.
    const std::string svg = file_bytes(lf.dir / "sweep.svg");
    CHECK((svg.rfind("<?xml", 0) == 0 || svg.rfind("<svg", 0) == 0));
    CHECK(svg.find("</svg>") != std::string::npos);

    // Markdown: a table (header, separator, rows) with the CSV's rows, as drr-sweep printed it.
    const std::string markdown = file_bytes(lf.dir / "sweep.md");
    std::vector<std::vector<std::string>> rows;
    bool header = false, separator = false;
    for (const std::string &line : lines_of(markdown)) {
        if (line.rfind("| method |", 0) == 0) {
            header = true;
        } else if (line.rfind("|---", 0) == 0) {
            separator = header;
        } else if (line.rfind("| ", 0) == 0) {
            CHECK(separator);
            const std::vector<std::string> cells = split_on(line, '|');  // "", method, type, ...
            REQUIRE(cells.size() > 3);
            rows.push_back({trimmed(cells[1]), trimmed(cells[2])});
            if (rows.back()[0] == "lightfield") CHECK(trimmed(cells[3]) == "20 / 6");
        }
    }
    CHECK(header);
    CHECK(rows == expected);
    CHECK_MESSAGE(mentions(sweep, markdown), "stdout has not the Markdown file's table");
}

TEST_CASE("The shipped default scene file describes the built-in default scene") {
    const Result builtin = run(slab_tool + " --plan");
    const Result shipped = run(slab_tool + " --plan --scene " + source_dir + "/host_tools/scenes/default.json");
    REQUIRE_MESSAGE(builtin.exit_code == 0, builtin.output);
    REQUIRE_MESSAGE(shipped.exit_code == 0, shipped.output);
    CHECK(mentions(builtin, "view 0: slab"));
    CHECK(builtin.output == shipped.output);
}

// A path without {view} on a scene of several views would let view 1's slab replace view 0's.
TEST_CASE("drr-slab refuses an --out path without {view} for a scene of several views") {
    LightFieldScene lf;
    const std::string two_views = lf.write_scene("two.json", "", ap_view + ", " + gantry_view(90));
    const Result built = run(slab_tool + " --scene " + two_views + " --out " + lf.dir / "one.slab");
    CHECK_MESSAGE(built.exit_code != 0, built.output);
    CHECK_MESSAGE(mentions(built, "{view}"), built.output);
}

// Shards carry the whole slab's value type (their samples are float32), so a merge needs no scene:
// the shards of an f32 scene merge into the f32 slab a direct build writes.
TEST_CASE("drr-slab --merge without --scene gives the direct build's bytes (once measured)") {
    LightFieldScene lf;
    std::string text = file_bytes(lf.scene);
    const std::size_t at = text.find(R"("value_type": "u16")");
    REQUIRE(at != std::string::npos);
    const std::string f32_scene = lf.dir / "f32.json";
    write_file(f32_scene, text.replace(at, 19, R"("value_type": "f32")"));
    const Result direct = run(slab_tool + " --scene " + f32_scene + " --out " + lf.dir / "direct.slab");
    REQUIRE_MESSAGE(direct.exit_code == 0, direct.output);
    for (int k = 0; k < 2; ++k)
        REQUIRE(run(slab_tool + " --scene " + f32_scene + " --shard " + std::to_string(k) + "/2 --out " +
                    lf.dir / "part.slab")
                    .exit_code == 0);
    const Result merged = run(slab_tool + " --merge --out " + lf.dir / "merged.slab" + " " +
                              lf.dir / "part.slab.shard0of2" + " " + lf.dir / "part.slab.shard1of2");
    REQUIRE_MESSAGE(merged.exit_code == 0, merged.output);
    const Result measured = run(slab_tool + " --scene " + f32_scene + " --measure " + lf.dir / "merged.slab");
    REQUIRE_MESSAGE(measured.exit_code == 0, measured.output);
    CHECK_MESSAGE(same_file_bytes(lf.dir / "merged.slab", lf.dir / "direct.slab"), merged.output);
}

// File arguments mean shards to merge; anywhere else they are a mistake, not something to ignore.
TEST_CASE("drr-slab refuses file arguments without --merge") {
    LightFieldScene lf;
    const Result stray = run(slab_tool + " --scene " + lf.scene + " --plan " + lf.dir / "stray.slab");
    CHECK_MESSAGE(stray.exit_code != 0, stray.output);
}

TEST_CASE("drr-register recovers the pose of noise-free radiographs of two views, and prints it as JSON") {
    LightFieldScene lf;
    const std::string two = lf.write_scene("two.json", "", gantry_view(-45) + ", " + gantry_view(45));
    const Pose truth{1.3, -0.7, 0.9, 2.6, -1.8, 1.2};
    for (int v = 0; v < 2; ++v) {
        const Result made = lf.render(two, "--method siddon --view " + std::to_string(v), truth,
                                      "view" + std::to_string(v) + ".tif");
        REQUIRE_MESSAGE(made.exit_code == 0, made.output);
    }
    const std::string radiographs = " --radiograph " + lf.dir / "view0.tif" + " --radiograph " + lf.dir / "view1.tif";
    const Result found = run(register_tool + " --scene " + two + radiographs + " --measure ncc --json");
    REQUIRE_MESSAGE(found.exit_code == 0, found.output);
    CHECK(mentions(found, R"("outcome": "converged")"));
    // The pose, read back from the JSON: within the search's final steps (0.05 deg, 0.1 mm) and
    // the 6 mm voxels' blur of the cost, 0.2 of a unit.
    const double expected[6] = {truth[0], truth[1], truth[2], truth[3], truth[4], truth[5]};
    const char *names[6] = {"rx_deg", "ry_deg", "rz_deg", "tx_mm", "ty_mm", "tz_mm"};
    const std::size_t pose_at = found.output.find("\"pose\"");
    REQUIRE(pose_at != std::string::npos);
    for (int k = 0; k < 6; ++k) {
        CAPTURE(names[k]);
        const std::size_t at = found.output.find(std::string("\"") + names[k] + "\": ", pose_at);
        REQUIRE(at != std::string::npos);
        const double value = std::stod(found.output.substr(at + std::strlen(names[k]) + 4));
        CHECK(std::abs(value - expected[k]) < 0.2);
    }
    // Human-readable output names the outcome and every parameter; a radiograph of the wrong size
    // and an unknown measure are refused.
    const Result text = run(register_tool + " --scene " + two + radiographs + " --max-evaluations 20");
    REQUIRE_MESSAGE(text.exit_code == 0, text.output);
    CHECK(mentions(text, "evaluation budget reached"));
    CHECK(mentions(text, "tz_mm"));
    // One radiograph for the one view of lf.scene (64 x 48), so that the count matches and the
    // size is what is refused.
    const std::vector<float> narrow(32 * 48, 1.0f);
    drr::io::write_tiff_float(lf.dir / "narrow.tif", narrow.data(), 32, 48);
    const Result small = run(register_tool + " --scene " + lf.scene + " --radiograph " + lf.dir / "narrow.tif");
    CHECK(small.exit_code != 0);
    CHECK_MESSAGE(mentions(small, "narrow.tif: 32x48 pixels, view 0 has 64x48"), small.output);
    // Two radiographs for that one view is the count, not the size.
    const Result many = run(register_tool + " --scene " + lf.scene + radiographs);
    CHECK(many.exit_code != 0);
    CHECK_MESSAGE(mentions(many, "2 radiographs for a scene of 1 view(s)"), many.output);
    const Result measure = run(register_tool + " --scene " + two + radiographs + " --measure xyz");
    CHECK(measure.exit_code != 0);
    CHECK(mentions(measure, "xyz"));
}

TEST_CASE("drr-register-bench --polychromatic registers without and with the beam-hardening correction") {
    LightFieldScene lf;
    const std::string two = lf.write_scene("two.json", "", gantry_view(-45) + ", " + gantry_view(45));
    const Result bench = run(register_bench_tool + " --scene " + two +
                             " --polychromatic --corrections none,polynomial --methods siddon --raycast-trials 1 "
                             "--trials 1 --one-view-trials 0 --csv " +
                             lf.dir / "b.csv");
    REQUIRE_MESSAGE(bench.exit_code == 0, bench.output);
    CHECK(mentions(bench, "correction from a water step wedge to"));
    CHECK(mentions(bench, "| poly, uncorrected |"));
    CHECK(mentions(bench, "| poly, corrected |"));
    // The correction brings the DRRs closer to the polychromatic signal: its RMS is the smaller.
    const std::vector<std::string> rms =
        captures(bench.output, "uncorrected [0-9.]+ and ([0-9.]+), corrected [0-9.]+ and ([0-9.]+)");
    REQUIRE(rms.size() == 2);
    CHECK(std::stod(rms[1]) < 0.5 * std::stod(rms[0]));
    const std::string csv = file_bytes(lf.dir / "b.csv");
    CHECK(std::count(csv.begin(), csv.end(), '\n') == 3);  // header and two rows
    const Result refused = run(register_bench_tool + " --scene " + two + " --corrections polynomial --trials 1");
    CHECK(refused.exit_code != 0);
    CHECK(mentions(refused, "corrects a polychromatic beam: add --polychromatic"));
}

TEST_CASE("drr-capture-range starts each registration in its slice of initial mTRE and bins the outcomes") {
    LightFieldScene lf;
    const std::string two = lf.write_scene("two.json", "", gantry_view(-45) + ", " + gantry_view(45));
    const Result bench = run(capture_range_tool + " --scene " + two +
                             " --starts 4 --beyond-starts 2 --range-mm 8 --bin-mm 4 --beyond-mm 12 --measures ncc,gc"
                             " --levels 1 --max-evaluations 300 --calibration-starts 2 --csv " +
                             lf.dir / "bins.csv" + " --cases " + lf.dir / "cases.csv" + " --svg " + lf.dir / "c.svg");
    REQUIRE_MESSAGE(bench.exit_code == 0, bench.output);
    CHECK(mentions(bench, "| siddon | ncc | 6 |"));
    CHECK(mentions(bench, "| siddon | gc | 6 |"));
    CHECK(mentions(bench, "| method, measure | 0-4 mm | 4-8 mm | 8-12 mm |"));
    // The bar each arm was given, from its two calibration registrations, and how many results doubted.
    const std::vector<std::string> bar = captures(bench.output, "\\| siddon \\| ncc \\| 6 \\|[^\n]*\\| ([0-9.]+) \\| "
                                                               "([0-9]+) of ([0-9]+) \\| ([0-9]+) of ([0-9]+) \\|");
    REQUIRE(bar.size() == 5);
    CHECK(std::stod(bar[0]) > 0.5);  // 0.95 times a noisy NCC near 1
    CHECK(std::stoi(bar[2]) + std::stoi(bar[4]) == 6);
    CHECK(mentions(bench, "min_similarity 0.95 times the median similarity of 2 registrations"));
    // Start k of the n over [lo, hi) lies in the k-th of n equal slices: 0-2, 2-4, 4-6, 6-8 mm, then
    // 8-10 and 10-12 mm beyond; every registration is a line of the cases.
    std::istringstream cases(file_bytes(lf.dir / "cases.csv"));
    std::string line;
    std::getline(cases, line);
    CHECK(line.rfind("method,measure,start,initial_mtre_mm,final_mtre_mm,", 0) == 0);
    int lines = 0;
    while (std::getline(cases, line)) {
        std::istringstream fields(line);
        std::string method, measure, start, initial;
        std::getline(fields, method, ',');
        std::getline(fields, measure, ',');
        std::getline(fields, start, ',');
        std::getline(fields, initial, ',');
        const int k = std::stoi(start);
        CAPTURE(line);
        CHECK(std::stod(initial) >= 2.0 * k - 1e-6);
        CHECK(std::stod(initial) <= 2.0 * (k + 1) + 1e-6);
        ++lines;
    }
    CHECK(lines == 2 * 6);
    const std::string bins = file_bytes(lf.dir / "bins.csv");
    CHECK(std::count(bins.begin(), bins.end(), '\n') == 1 + 2 * 3);  // header, three bins per measure
    CHECK(file_bytes(lf.dir / "c.svg").find("</svg>") != std::string::npos);
    const Result refused = run(capture_range_tool + " --scene " + two + " --starts 2 --bin-mm 0");
    CHECK(refused.exit_code != 0);
    CHECK(mentions(refused, "positive --range-mm, --bin-mm"));
}

TEST_CASE("drr-capture-range registers radiographs that Plastimatch rendered of the CT it moved") {
    if (std::system("command -v plastimatch >/dev/null 2>&1") != 0) {
        MESSAGE("plastimatch is not installed: skipped (toolchain/setup.sh --with-plastimatch)");
        return;
    }
    LightFieldScene lf;
    const std::string two = lf.write_scene("two.json", "", gantry_view(-45) + ", " + gantry_view(45));
    const Result bench = run(capture_range_tool + " --scene " + two + " --radiographs plastimatch --work-dir " +
                             lf.dir / "peer" +
                             " --starts 4 --beyond-starts 0 --range-mm 6 --bin-mm 6 --measures ncc --levels 1"
                             " --max-evaluations 400 --calibration-starts 0 --cases " + lf.dir / "cases.csv");
    REQUIRE_MESSAGE(bench.exit_code == 0, bench.output);
    CHECK(mentions(bench, "radiographs rendered by Plastimatch"));
    // Truths up to 5 degrees and 10 mm from the identity: a sign or axis the two programs did not
    // share would leave the registrations tens of mm off; every one must end within 2 mm.
    CHECK(mentions(bench, "| siddon, ncc | 100% (4) |"));
    CHECK(fs::exists(lf.dir / "peer/moved.mha"));
    const Result refused = run(capture_range_tool + " --scene " + two + " --radiographs other --starts 1");
    CHECK(refused.exit_code != 0);
    CHECK(mentions(refused, "--radiographs must be siddon or plastimatch"));
}

TEST_CASE("drr-register-bench reports every method and measure it ran, in Markdown and CSV") {
    LightFieldScene lf;
    const std::string two = lf.write_scene("two.json", "", gantry_view(-45) + ", " + gantry_view(45));
    const Result bench =
        run(register_bench_tool + " --scene " + two +
            " --trials 2 --raycast-trials 1 --one-view-trials 1 --measures ncc,mi --optimizers best-neighbour,nelder-mead"
            " --levels 2 --raycast-optimizers nelder-mead --raycast-levels 1 --csv " +
            lf.dir / "r.csv" + " --svg " + lf.dir / "r.svg" + " --cases " + lf.dir / "cases.csv");
    REQUIRE_MESSAGE(bench.exit_code == 0, bench.output);
    // method | measure | optimizer | levels | views | trials
    CHECK(mentions(bench, "| lightfield | ncc | best-neighbour | 2 | 2 | 2 |"));
    CHECK(mentions(bench, "| lightfield | ncc | nelder-mead | 2 | 2 | 2 |"));
    CHECK(mentions(bench, "| lightfield | mi | best-neighbour | 2 | 2 | 2 |"));
    CHECK(mentions(bench, "| lightfield | mi | nelder-mead | 2 | 2 | 2 |"));
    CHECK(mentions(bench, "| lightfield | ncc | best-neighbour | 3 | 1 | 1 |"));  // one view, the defaults
    CHECK(mentions(bench, "| siddon | ncc | nelder-mead | 1 | 2 | 1 |"));
    const std::string csv = file_bytes(lf.dir / "r.csv");
    CHECK(std::count(csv.begin(), csv.end(), '\n') == 7);  // header and six rows
    const std::string cases = file_bytes(lf.dir / "cases.csv");
    CHECK(std::count(cases.begin(), cases.end(), '\n') == 1 + 4 * 2 + 1 + 1);  // header and one line a registration
    CHECK(file_bytes(lf.dir / "r.svg").find("</svg>") != std::string::npos);
}
