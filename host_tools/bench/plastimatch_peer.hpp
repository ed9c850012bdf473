// SPDX-License-Identifier: Apache-2.0
#pragma once
// Plastimatch's `drr` as the peer of the benchmark: its geometry expressed as a drr_view, and a
// run of the installed program with its own in-process timing. See shared PLASTIMATCH.md.
#include <optional>
#include <string>
#include <vector>

#include "drr/drr.h"

namespace drr::bench {

struct PeerGeometry {
    double sad_mm = 1000.0;
    double sid_mm = 1500.0;
    int cols = 512;
    int rows = 512;
    double detector_mm[2] = {400.0, 400.0};  // detector size along a row (cols) and along a column (rows)
    double isocenter_mm[3] = {0.0, 0.0, 0.0};
};

// The view Plastimatch renders at `angle_deg`, in the room frame of an identity pose with the CT's
// isocenter_mm at the origin: source SAD (cos a, -sin a, 0), detector up vector (0, 0, 1) with
// row 0 on its side, columns along vup x (source direction).
drr_view plastimatch_view(const PeerGeometry &g, double angle_deg);

// True when a `plastimatch` program is on PATH.
bool plastimatch_available();

struct PeerRun {
    double seconds = 0.0;       // its "Total time" line: in-process render time
    std::vector<float> pixels;  // line integrals (its output x 10: it works in cm), row 0 first
};

// What the peer makes of the voxels: its own HU-to-mu conversion (`-P preprocess`, its default:
// 0 at or below -800 HU, else 0.022 (1 + HU / 1000) per mm), or the values as mu per mm (`-P none`).
enum class PeerValues { hu_preprocess, raw };

// Runs `plastimatch drr -i exact` on `ct_path` with OMP_NUM_THREADS=threads in `work_dir`.
// Returns nothing when the program fails or its output cannot be read.
std::optional<PeerRun> run_plastimatch(const std::string &ct_path, const PeerGeometry &g, double angle_deg,
                                       int threads, const std::string &work_dir,
                                       PeerValues values = PeerValues::hu_preprocess);

}  // namespace drr::bench
