// SPDX-License-Identifier: Apache-2.0
// Fuzz target: the scene parser on any text. It must give a scene or a std::runtime_error (whose
// message names the file and the key), never a crash or another exception; a scene it accepts
// must give a configuration the library takes.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "common/scene.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
    const std::string text(reinterpret_cast<const char *>(data), size);
    try {
        const drr::tools::Scene scene = drr::tools::parse_scene(text, "/fuzz/scene.json");
        const drr_config cfg = drr::tools::scene_config(scene, 0);
        drr::fuzz::expect(drr_context_size(&cfg) > 0, "an accepted scene gives a configuration the library refuses");
        drr::fuzz::count_accepted("scene");
    } catch (const std::runtime_error &) {
        // refused with a message
    }
    return 0;
}
