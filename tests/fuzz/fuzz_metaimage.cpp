// SPDX-License-Identifier: Apache-2.0
// Fuzz target: the MetaImage reader on any bytes. The input is written to a file of its own
// (the reader takes a path: LOCAL data, zlib streams and the size checks all run as for a real
// file); it must give a volume or a FileError, nothing else: no crash, no other exception, no
// allocation beyond what the file's own bytes can fill. An accepted volume must have dims >= 1,
// finite positive spacing, a finite origin and the voxels its dims say.
#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>

#include <unistd.h>

#include "fuzz_support.hpp"
#include "io/metaimage.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
    static const std::string path = "/tmp/drr-fuzz-metaimage-" + std::to_string(getpid()) + ".mha";
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char *>(data), std::streamsize(size));
        drr::fuzz::expect(bool(out), "cannot write the input file");
    }
    try {
        const drr::ct::Volume v = drr::io::read_metaimage(path);
        // What it accepted is consistent: the voxels the dims say, finite positive spacing, a
        // finite origin.
        std::size_t count = 1;
        for (int a = 0; a < 3; ++a) {
            drr::fuzz::expect(v.dims[a] > 0, "accepted a non-positive dimension");
            drr::fuzz::expect(std::isfinite(v.spacing_mm[a]) && v.spacing_mm[a] > 0, "accepted a bad spacing");
            drr::fuzz::expect(std::isfinite(v.origin_mm[a]), "accepted a non-finite origin");
            count *= std::size_t(v.dims[a]);
        }
        drr::fuzz::expect(count == (v.kind == drr::ct::VoxelKind::i16 ? v.i16.size() : v.f32.size()),
                          "voxel count differs from the dims");
        drr::fuzz::count_accepted(v.kind == drr::ct::VoxelKind::i16 ? "metaimage i16 volume" : "metaimage f32 volume");
    } catch (const drr::io::FileError &) {
        // refused, with a message: what a bad file must get
    }
    return 0;
}
