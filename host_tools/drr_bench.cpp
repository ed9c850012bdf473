// SPDX-License-Identifier: Apache-2.0
// drr-bench: ms per DRR of each method and thread count on the reference setup (256^3 CT at
// 2 mm, 512^2 detector of 400 mm, SAD 1000, SID 1500, 8 gantry angles), optionally next to
// Plastimatch's `drr` on the same volume, geometry and threads. Prints Markdown tables.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/plastimatch_peer.hpp"
#include "common/ct_input.hpp"
#include "common/median.hpp"
#include "common/parse.hpp"
#include "common/session.hpp"
#include "common/tool_main.hpp"
#include "tools/machine.hpp"

namespace {

using namespace drr::tools;
using drr::bench::PeerGeometry;

struct Options {
    std::string ct;
    std::string units = "hu";
    std::string patient_setup;
    std::string calibration;
    double mu_water = 0.0;
    std::string size = "512x512";
    double detector_mm = 400.0;
    double sad = 1000.0;
    double sid = 1500.0;
    int views = 8;
    std::string angles;
    std::string geometry = "gantry";
    std::string threads = "1,2";
    std::string methods = "siddon,trilinear";
    double step = 0.0;
    int repeats = 5;
    bool plastimatch = false;
    std::string work_dir;
};

std::vector<double> view_angles(const Options &o) {
    if (!o.angles.empty()) return parse_number_list(o.angles, "--angles");
    std::vector<double> angles;
    for (int v = 0; v < o.views; ++v) angles.push_back(360.0 * v / o.views);
    return angles;
}

drr_view make_view(const Options &o, const PeerGeometry &g, double angle) {
    if (o.geometry == "plastimatch") return drr::bench::plastimatch_view(g, angle);
    drr_view view;
    check(drr_view_from_gantry(o.sad, o.sid, angle, g.cols, g.rows, o.detector_mm / g.cols, &view),
          "drr_view_from_gantry");
    view.pixel_mm[1] = o.detector_mm / g.rows;
    return view;
}

int run(const Options &o) {
    if (o.geometry != "gantry" && o.geometry != "plastimatch")
        throw std::invalid_argument("--geometry must be gantry or plastimatch");
    const std::array<int, 2> size = parse_size(o.size);
    const std::vector<int> thread_counts = parse_int_list(o.threads, "--threads");
    std::vector<int32_t> methods;
    for (const std::string &name : {std::string("siddon"), std::string("trilinear")})
        if (o.methods.find(name) != std::string::npos) methods.push_back(method_from_name(name));
    if (methods.empty()) throw std::invalid_argument("--methods names neither siddon nor trilinear");
    const std::vector<double> angles = view_angles(o);

    CtRequest request;
    request.path = o.ct;
    request.units = units_from_name(o.units);
    request.mu_water_per_mm = o.mu_water;
    request.patient_setup = o.patient_setup;
    if (!o.calibration.empty()) request.calibration = read_calibration_curve(o.calibration);
    CtInput ct = load_ct(request);
    const std::array<double, 3> iso = ct.in_ct_frame(ct.voxels.centre_mm());
    PeerGeometry g;
    g.sad_mm = o.sad;
    g.sid_mm = o.sid;
    g.cols = size[0];
    g.rows = size[1];
    g.detector_mm[0] = g.detector_mm[1] = o.detector_mm;
    for (int a = 0; a < 3; ++a) g.isocenter_mm[a] = iso[a];

    std::map<int, std::unique_ptr<Session>> sessions;
    for (int threads : thread_counts) {
        drr_config config = make_config(threads, int(angles.size()), size[0], size[1],
                                        DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR, o.step);
        config.calibration = ct.calibration.empty() ? 0 : 1;
        auto session = std::make_unique<Session>(config);
        session->set_volume(ct.volume, iso.data());
        for (std::size_t v = 0; v < angles.size(); ++v) session->set_view(int(v), make_view(o, g, angles[v]));
        sessions[threads] = std::move(session);
    }

    // Repeats outermost, so that a slow spell of this shared machine touches every row alike.
    std::map<std::pair<int32_t, int>, std::vector<double>> ms;
    std::map<std::pair<int32_t, std::size_t>, std::vector<double>> ms_by_view;  // at the last thread count
    std::vector<float> image;
    const drr_pose identity{0, 0, 0, 0, 0, 0};
    for (int r = 0; r < o.repeats; ++r)
        for (int threads : thread_counts)
            for (int32_t method : methods)
                for (std::size_t v = 0; v < angles.size(); ++v) {
                    const auto start = std::chrono::steady_clock::now();
                    sessions[threads]->render(int(v), method, identity, image);
                    const double elapsed =
                        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
                    ms[{method, threads}].push_back(elapsed);
                    if (threads == thread_counts.back()) ms_by_view[{method, v}].push_back(elapsed);
                }

    std::printf("Machine: %s\n", drr::bench::describe_machine().c_str());
    std::printf("CT: %s (%dx%dx%d, %.3g x %.3g x %.3g mm, %s voxels); detector %dx%d, %.0f mm, SAD %.0f, SID %.0f; "
                "%zu views (%s geometry); %d repeats\n\n",
                ct.description.c_str(), ct.volume.dims[0], ct.volume.dims[1], ct.volume.dims[2],
                ct.volume.spacing_mm[0], ct.volume.spacing_mm[1], ct.volume.spacing_mm[2],
                ct.volume.voxel_type == DRR_VOXEL_I16_HU ? "int16 HU" : "float mu", size[0], size[1], o.detector_mm,
                o.sad, o.sid, angles.size(), o.geometry.c_str(), o.repeats);
    std::printf("| method | threads | median ms/DRR | min ms/DRR | speed-up | parallel efficiency |\n");
    std::printf("|---|---|---|---|---|---|\n");
    for (int32_t method : methods) {
        const double base = median(ms[{method, thread_counts.front()}]);
        for (int threads : thread_counts) {
            const std::vector<double> &t = ms[{method, threads}];
            const double speedup = base / median(t);
            std::printf("| %s | %d | %.1f | %.1f | %.2f | %.0f%% |\n", method_name(method), threads, median(t),
                        *std::min_element(t.begin(), t.end()), speedup,
                        100.0 * speedup * thread_counts.front() / threads);
        }
    }

    std::printf("\nPer view at %d thread%s (median ms/DRR):\n\n| gantry angle |", thread_counts.back(),
                thread_counts.back() == 1 ? "" : "s");
    for (int32_t method : methods) std::printf(" %s |", method_name(method));
    std::printf("\n|---|");
    for (std::size_t m = 0; m < methods.size(); ++m) std::printf("---|");
    std::printf("\n");
    for (std::size_t v = 0; v < angles.size(); ++v) {
        std::printf("| %g |", angles[v]);
        for (int32_t method : methods) std::printf(" %.1f |", median(ms_by_view[{method, v}]));
        std::printf("\n");
    }

    if (!o.plastimatch) return 0;
    if (o.ct.empty()) throw std::invalid_argument("--plastimatch needs --ct (Plastimatch reads the file)");
    // Plastimatch ignores a MetaImage's direction matrix (PLASTIMATCH.md): like for like needs none.
    if (!o.calibration.empty())
        throw std::invalid_argument("--plastimatch compares the linear formula: Plastimatch has no calibration curve");
    if (ct.voxels.direction != drr::ct::identity_matrix || ct.setup != PatientSetup::room)
        throw std::invalid_argument(
            "--plastimatch needs a CT whose voxel axes are the room's: Plastimatch ignores "
            "direction matrices and patient setups");
    if (!drr::bench::plastimatch_available()) {
        std::printf("\nPlastimatch: not installed (apt-get install plastimatch), no comparison.\n");
        return 0;
    }
    const std::string work = o.work_dir.empty() ? std::filesystem::temp_directory_path().string() + "/drr-bench-peer"
                                                : o.work_dir;
    std::filesystem::create_directories(work);
    const std::string ct_path = std::filesystem::absolute(o.ct).string();
    std::printf("\nPlastimatch `drr -i exact` on the same CT, geometry and threads (its own \"Total time\", "
                "median over angles and repeats), beside this library's Siddon:\n\n");
    std::printf("| threads | Plastimatch ms/DRR | this library, siddon ms/DRR | ratio | largest difference / largest value |\n");
    std::printf("|---|---|---|---|---|\n");
    for (int threads : thread_counts) {
        std::vector<double> peer_ms;
        double worst = 0.0;
        for (int r = 0; r < std::min(o.repeats, 3); ++r)
            for (std::size_t v = 0; v < angles.size(); ++v) {
                const auto run = drr::bench::run_plastimatch(ct_path, g, angles[v], threads, work);
                if (!run) throw std::runtime_error("plastimatch drr failed (see its output in " + work + ")");
                peer_ms.push_back(run->seconds * 1000.0);
                if (r > 0) continue;
                sessions[threads]->render(int(v), DRR_METHOD_SIDDON, identity, image);
                double peak = 0.0, diff = 0.0;
                for (std::size_t p = 0; p < image.size(); ++p) {
                    peak = std::max(peak, double(image[p]));
                    diff = std::max(diff, std::abs(double(image[p]) - double(run->pixels[p])));
                }
                worst = std::max(worst, peak > 0 ? diff / peak : diff);
            }
        const double ours = median(ms[{DRR_METHOD_SIDDON, threads}]);
        std::printf("| %d | %.1f | %.1f | %.1fx | %.2g |\n", threads, median(peer_ms), ours, median(peer_ms) / ours,
                    worst);
    }
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    Options o;
    CLI::App app{"drr-bench: ms per DRR for each method and thread count (median of repeats), speed-up and "
                 "parallel efficiency, optionally beside Plastimatch's drr. Prints Markdown."};
    app.add_option("--ct", o.ct,
                   "CT as MetaImage or a folder holding one DICOM CT series; without it, the default torso "
                   "phantom (256^3 at 2 mm)")
        ->check(CLI::ExistingPath);
    app.add_option("--units", o.units, "what the CT's voxels hold: hu or mu")->capture_default_str();
    app.add_option("--calibration", o.calibration, "CSV of the HU-to-mu curve, replacing the linear formula")
        ->check(CLI::ExistingFile);
    app.add_option("--patient-setup", o.patient_setup,
                   "HFS, FFS, HFP or FFP (default: a series' Patient Position, else the CT's axes are the room's)");
    app.add_option("--mu-water", o.mu_water, "mu of water per mm (0: 0.02; Plastimatch uses 0.022)")
        ->capture_default_str();
    app.add_option("--size", o.size, "detector COLSxROWS")->capture_default_str();
    app.add_option("--detector", o.detector_mm, "detector side, mm")->capture_default_str();
    app.add_option("--sad", o.sad, "source to isocentre, mm")->capture_default_str();
    app.add_option("--sid", o.sid, "source to detector, mm")->capture_default_str();
    app.add_option("--views", o.views, "gantry angles evenly spread over 360 degrees")
        ->capture_default_str()
        ->check(CLI::Range(1, DRR_MAX_VIEWS));
    app.add_option("--angles", o.angles, "explicit gantry angles in degrees, e.g. 0,30,45,90");
    app.add_option("--geometry", o.geometry,
                   "gantry (rotation about room y, DESIGN.md) or plastimatch (rotation about z, its detector axes)")
        ->capture_default_str();
    app.add_option("--threads", o.threads, "thread counts to compare")->capture_default_str();
    app.add_option("--methods", o.methods, "siddon,trilinear")->capture_default_str();
    app.add_option("--step", o.step, "trilinear step, mm (0: smallest spacing)")->capture_default_str();
    app.add_option("--repeats", o.repeats, "renders of every view per method and thread count")
        ->capture_default_str()
        ->check(CLI::Range(1, 1000));
    app.add_flag("--plastimatch", o.plastimatch, "also run Plastimatch's drr (needs --ct) and compare images");
    app.add_option("--work-dir", o.work_dir, "folder for Plastimatch's output files");
    return drr::tools::parse_and_run(app, argc, argv, "drr-bench", [&] { return run(o); });
}
