// SPDX-License-Identifier: Apache-2.0
#include "bench/plastimatch_peer.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace drr::bench {

drr_view plastimatch_view(const PeerGeometry &g, double angle_deg) {
    const double a = angle_deg * 3.14159265358979323846 / 180.0;
    const double nrm[3] = {std::cos(a), -std::sin(a), 0.0};
    drr_view view;
    for (int i = 0; i < 3; ++i) {
        view.source_mm[i] = g.sad_mm * nrm[i];
        view.detector_center_mm[i] = view.source_mm[i] - g.sid_mm * nrm[i];
    }
    // Columns along vup x nrm, rows along -((nrm x vup) x nrm) = -vup, for vup = (0, 0, 1).
    view.detector_u[0] = std::sin(a);
    view.detector_u[1] = std::cos(a);
    view.detector_u[2] = 0.0;
    view.detector_v[0] = 0.0;
    view.detector_v[1] = 0.0;
    view.detector_v[2] = -1.0;
    view.pixel_mm[0] = g.detector_mm[0] / g.cols;
    view.pixel_mm[1] = g.detector_mm[1] / g.rows;
    view.cols = g.cols;
    view.rows = g.rows;
    return view;
}

bool plastimatch_available() { return std::system("command -v plastimatch >/dev/null 2>&1") == 0; }

std::optional<PeerRun> run_plastimatch(const std::string &ct_path, const PeerGeometry &g, double angle_deg,
                                       int threads, const std::string &work_dir, PeerValues values) {
    const double pi = 3.14159265358979323846;
    std::ostringstream cmd;
    cmd << std::setprecision(12);
    // 1.9.4 reads -y in radians (its -N step in degrees); -r and -z are columns then rows.
    cmd << "cd '" << work_dir << "' && OMP_NUM_THREADS=" << threads << " plastimatch drr -A cpu -i exact -t raw"
        << (values == PeerValues::raw ? " -P none" : "")
        << " --sad " << g.sad_mm << " --sid " << g.sid_mm << " -r \"" << g.cols << ' ' << g.rows << "\""
        << " -z \"" << g.detector_mm[0] << ' ' << g.detector_mm[1] << "\"" << " -o \"" << g.isocenter_mm[0] << ' '
        << g.isocenter_mm[1] << ' ' << g.isocenter_mm[2] << "\"" << " -y " << angle_deg * pi / 180.0
        << " -a 1 -I '" << ct_path << "' -O peer 2>&1";
    FILE *pipe = popen(cmd.str().c_str(), "r");
    if (pipe == nullptr) return std::nullopt;
    PeerRun run;
    bool timed = false;
    char line[512];
    while (std::fgets(line, sizeof line, pipe) != nullptr)
        if (std::sscanf(line, "Total time: %lf", &run.seconds) == 1) timed = true;
    if (pclose(pipe) != 0 || !timed) return std::nullopt;

    std::ifstream raw(work_dir + "/peer0000.raw", std::ios::binary);
    run.pixels.resize(std::size_t(g.cols) * std::size_t(g.rows));
    raw.read(reinterpret_cast<char *>(run.pixels.data()), std::streamsize(run.pixels.size() * sizeof(float)));
    if (!raw) return std::nullopt;
    for (float &p : run.pixels) p *= 10.0f;
    return run;
}

}  // namespace drr::bench
