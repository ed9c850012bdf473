// SPDX-License-Identifier: Apache-2.0
// Patient orientation end to end. One asymmetric phantom, a bone block at the patient's left,
// anterior and superior, is written by the tests as DICOM series (axial, coronal, oblique) and as
// a MetaImage file with a direction matrix, for each patient setup; drr-render draws it at gantry
// 0 and 90, and every pixel must be the closed-form chord through the block where IEC 61217 puts
// that patient in the room.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "dicom_support.hpp"
#include "io/metaimage.hpp"
#include "io/tiff.hpp"

namespace {

using namespace drr::test;
using Vec = std::array<double, 3>;

constexpr double pi = 3.14159265358979323846;

Vec operator+(const Vec &a, const Vec &b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec operator-(const Vec &a, const Vec &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec operator*(double k, const Vec &a) { return {k * a[0], k * a[1], k * a[2]}; }
double dot(const Vec &a, const Vec &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec cross(const Vec &a, const Vec &b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// Where a setup puts the patient's left, anterior and superior in the room (x to the right of one
// facing the gantry, y toward the gantry, z up), as IEC 61217 and the treatment room describe it:
// head first puts the head toward the gantry, supine the face up.
struct Setup {
    const char *name;
    Vec left, anterior, superior;
};
const Setup setups[] = {{"HFS", {1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
                        {"FFS", {-1, 0, 0}, {0, 0, 1}, {0, -1, 0}},
                        {"HFP", {-1, 0, 0}, {0, 0, -1}, {0, 1, 0}},
                        {"FFP", {1, 0, 0}, {0, 0, -1}, {0, -1, 0}}};

// A room point as a patient-frame offset (L, P, S) from the isocentre.
Vec to_patient(const Setup &s, const Vec &room) {
    return {dot(room, s.left), -dot(room, s.anterior), dot(room, s.superior)};
}

// A CT grid in the patient frame: voxel (i, j, k) centred at origin + i*s0*row + j*s1*col + k*s2*normal,
// with the bone block over voxels lo..hi (HU 1000, mu 0.04 per mm) in air.
struct Grid {
    Vec row{1, 0, 0}, col{0, 1, 0};
    Vec origin{0, 0, 0};
    std::array<double, 3> spacing{2, 2, 4};
    std::array<int, 3> dims{48, 48, 24};
    std::array<int, 3> lo{0, 0, 0}, hi{0, 0, 0};

    Vec normal() const { return cross(row, col); }
    Vec axis(int a) const { return a == 0 ? row : a == 1 ? col : normal(); }
    Vec at(double i, double j, double k) const {
        return origin + (i * spacing[0]) * row + (j * spacing[1]) * col + (k * spacing[2]) * normal();
    }
    Vec centre() const { return at(0.5 * (dims[0] - 1), 0.5 * (dims[1] - 1), 0.5 * (dims[2] - 1)); }
    Vec block_centre() const { return at(0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])); }
    double block_half(int a) const { return 0.5 * (hi[a] - lo[a] + 1) * spacing[std::size_t(a)]; }
    bool in_block(int i, int j, int k) const {
        return i >= lo[0] && i <= hi[0] && j >= lo[1] && j <= hi[1] && k >= lo[2] && k <= hi[2];
    }

    // Writes the series, one file per slice, named backwards so that names do not give the order.
    void write_series(const std::string &folder, const std::string &patient_position) const {
        std::filesystem::create_directories(folder);
        for (int k = 0; k < dims[2]; ++k) {
            DicomSlice s;
            const Vec p = at(0, 0, k);
            s.position = {p[0], p[1], p[2]};
            s.orientation = {row[0], row[1], row[2], col[0], col[1], col[2]};
            s.pixel_spacing = {spacing[1], spacing[0]};
            s.rows = dims[1];
            s.columns = dims[0];
            s.intercept = -1024.0;
            s.patient_position = patient_position;
            for (int j = 0; j < dims[1]; ++j)
                for (int i = 0; i < dims[0]; ++i)
                    s.stored.push_back(int16_t((in_block(i, j, k) ? 1000 : -1000) + 1024));
            REQUIRE(write_dicom_slice(folder + "/IM" + std::to_string(dims[2] - k), s));
        }
    }
    void write_metaimage(const std::string &path) const {
        drr::ct::Volume v;
        v.dims = dims;
        v.spacing_mm = spacing;
        v.origin_mm = origin;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) v.direction[std::size_t(3 * r + c)] = axis(c)[std::size_t(r)];
        v.i16.resize(v.voxel_count());
        for (int k = 0; k < dims[2]; ++k)
            for (int j = 0; j < dims[1]; ++j)
                for (int i = 0; i < dims[0]; ++i)
                    v.i16[(std::size_t(k) * dims[1] + j) * dims[0] + i] = int16_t(in_block(i, j, k) ? 1000 : -1000);
        drr::io::write_metaimage(path, v, true);
    }
};

// The block at L 10..40, P -40..-16 (anterior), S 12..36 mm: left, anterior, superior of the
// centre of a 96 x 96 x 96 mm volume centred on the patient-frame origin.
Grid axial() {
    Grid g;
    g.origin = {-47, -47, -46};
    g.lo = {29, 4, 15};
    g.hi = {43, 15, 20};
    return g;
}

// The same anatomy in coronal slices: rows along L, columns toward the feet, slices along P.
Grid coronal() {
    Grid g;
    g.row = {1, 0, 0};
    g.col = {0, 0, -1};
    g.origin = {-47, -47, 46};
    g.spacing = {2, 4, 2};
    g.dims = {48, 24, 48};
    g.lo = {29, 3, 4};
    g.hi = {43, 8, 15};
    return g;
}

// An oblique grid (turned 20 degrees about S, then tilted 10 degrees about its rows), its block
// one of voxels, so a box turned in the patient frame.
Grid oblique() {
    Grid g;
    const double a = 20.0 * pi / 180.0, b = 10.0 * pi / 180.0;
    g.row = {std::cos(a), std::sin(a), 0};
    g.col = {-std::sin(a) * std::cos(b), std::cos(a) * std::cos(b), std::sin(b)};
    g.spacing = {2, 2, 3};
    g.dims = {40, 40, 30};
    g.origin = Vec{5, -3, 2} - g.at(19.5, 19.5, 14.5);  // centred on (5, -3, 2)
    g.lo = {24, 6, 17};
    g.hi = {35, 15, 24};
    return g;
}

// Length of segment p0 -> p1 inside the block of `g` (all in the patient frame).
double chord_in_block(const Grid &g, const Vec &p0, const Vec &p1) {
    double t0 = 0.0, t1 = 1.0;
    for (int a = 0; a < 3; ++a) {
        const Vec e = g.axis(a);
        const double start = dot(p0 - g.block_centre(), e), run = dot(p1 - p0, e);
        double ta = (-g.block_half(a) - start) / run, tb = (g.block_half(a) - start) / run;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    return t1 > t0 ? (t1 - t0) * std::sqrt(dot(p1 - p0, p1 - p0)) : 0.0;
}

constexpr int cols = 96, rows = 80;
constexpr double pitch = 2.0, sad = 1000.0, sid = 1500.0;

// The DRR drr-render must give at gantry `deg` for the patient lying as `setup`, with the
// isocentre at patient-frame point `iso`: DESIGN.md's gantry shorthand, pose identity.
std::vector<double> expected_drr(const Grid &g, const Setup &setup, const Vec &iso, double deg) {
    const double c = std::cos(deg * pi / 180.0), s = std::sin(deg * pi / 180.0);
    const Vec source{sad * s, 0, sad * c}, detector = -(sid - sad) * Vec{s, 0, c}, u{c, 0, -s}, v{0, -1, 0};
    const Vec source_patient = iso + to_patient(setup, source);
    std::vector<double> image;
    for (int b = 0; b < rows; ++b)
        for (int a = 0; a < cols; ++a) {
            const Vec pixel = detector + ((a - 0.5 * (cols - 1)) * pitch) * u + ((b - 0.5 * (rows - 1)) * pitch) * v;
            image.push_back(0.04 * chord_in_block(g, source_patient, iso + to_patient(setup, pixel)));
        }
    return image;
}

// Renders `ct` (with `options`) at gantry 0 and 90 and compares every pixel with the closed form.
void check_renders(const Workdir &dir, const std::string &ct, const std::string &options, const Grid &g,
                   const Setup &setup, const Vec &iso) {
    for (double deg : {0.0, 90.0}) {
        CAPTURE(deg);
        const std::string out = dir / "drr.tif";
        const Result r = run(render_tool + " --ct " + ct + options + " --size " + std::to_string(cols) + "x" +
                             std::to_string(rows) + " --pixel 2 --gantry " + std::to_string(int(deg)) + " -o " + out);
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        const drr::io::Image image = drr::io::read_tiff_image(out);
        const std::vector<double> expected = expected_drr(g, setup, iso, deg);
        REQUIRE(image.pixels.size() == expected.size());
        int hit = 0, wrong = 0;
        double worst = 0.0;
        for (std::size_t p = 0; p < expected.size(); ++p) {
            hit += expected[p] > 0.0;
            const double error = std::abs(double(image.pixels[p]) - expected[p]);
            worst = std::max(worst, error);
            wrong += error > 1e-5 * (1.0 + expected[p]);
        }
        CHECK(hit > 200);  // the block's shadow lies on the detector
        CHECK_MESSAGE(wrong == 0, wrong, " pixels off the closed form, worst by ", worst);
    }
}

TEST_CASE("Patient setups: a series scanned HFS, FFS, HFP or FFP shows its block where that setup puts it") {
    Workdir dir;
    for (const Setup &setup : setups) {
        INFO("setup ", setup.name);
        const Grid g = axial();
        const std::string folder = dir / (std::string("axial-") + setup.name);
        g.write_series(folder, setup.name);
        // Patient Position read from the series; the isocentre at the volume centre.
        check_renders(dir, folder, "", g, setup, g.centre());
        // The same setup stated again is accepted; an isocentre is a patient-frame point.
        check_renders(dir, folder, std::string(" --patient-setup ") + setup.name + " --isocenter 25,-28,24", g, setup,
                      {25, -28, 24});
    }
}

TEST_CASE("Orientations: coronal and oblique series and a MetaImage direction matrix give the block where it lies") {
    Workdir dir;
    const Setup &hfs = setups[0], &ffp = setups[3];
    const Grid c = coronal();
    c.write_series(dir / "coronal", "HFS");
    check_renders(dir, dir / "coronal", "", c, hfs, c.centre());
    const Grid o = oblique();
    o.write_series(dir / "oblique", "FFP");
    check_renders(dir, dir / "oblique", "", o, ffp, o.centre());
    o.write_metaimage(dir / "oblique.mha");
    check_renders(dir, dir / "oblique.mha", " --patient-setup FFP", o, ffp, o.centre());
    // Coronal and axial slices of one anatomy are one CT: their DRRs agree to rounding.
    const Grid a = axial();
    a.write_series(dir / "axial", "HFS");
    std::vector<float> images[2];
    for (int n = 0; n < 2; ++n) {
        const std::string ct = dir / (n == 0 ? "axial" : "coronal");
        REQUIRE(run(render_tool + " --ct " + ct + " --size 96x80 --pixel 2 --gantry 30 --pose 2,-1,3,4,5,-6 -o " +
                    dir / "a.tif")
                    .exit_code == 0);
        images[n] = drr::io::read_tiff_image(dir / "a.tif").pixels;
    }
    const float peak = *std::max_element(images[0].begin(), images[0].end());
    CHECK(peak > 0.5f);
    for (std::size_t p = 0; p < images[0].size(); ++p) REQUIRE(std::abs(images[0][p] - images[1][p]) <= 1e-5f * peak);
}

TEST_CASE("Patient setups: a setup other than the series', none at all, or an unknown one is refused by name") {
    Workdir dir;
    const Grid g = axial();
    g.write_series(dir / "hfs", "HFS");
    g.write_series(dir / "untagged", "");
    g.write_metaimage(dir / "ct.mha");
    const auto refused = [&](const std::string &arguments, const std::string &words) {
        const Result r = run(render_tool + arguments + " --size 8x8 -o " + dir / "x.tif");
        CHECK_MESSAGE(r.exit_code != 0, arguments);
        CHECK_MESSAGE(r.output.find(words) != std::string::npos, r.output);
    };
    refused(" --ct " + dir / "hfs" + " --patient-setup FFS", "scanned HFS, the patient setup given is FFS");
    refused(" --ct " + dir / "untagged", "states no Patient Position (0018,5100)");
    refused(" --ct " + dir / "ct.mha" + " --patient-setup HFDL", "patient setup 'HFDL' is not supported");
    refused(" --ct " + dir / "ct.mha" + " --patient-setup hfs", "patient setup 'hfs' is not supported");
    refused(" --patient-setup HFS", "the default phantom lies in the room's axes already");
    // An untagged series with its setup given is read.
    CHECK(run(render_tool + " --ct " + dir / "untagged" + " --patient-setup HFP --size 8x8 -o " + dir / "x.tif")
              .exit_code == 0);
}

}  // namespace
