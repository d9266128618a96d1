// libFuzzer target: arbitrary bytes as an NFF scene (the Standard Procedural Databases' format).
// Whatever parses must keep the promises of scene.h that the renderer relies on.
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/scene/nff_parser.h"
#include "tests/fuzz/scene_invariants.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string input(reinterpret_cast<const char*>(data), size);
    auto scene = rayfarm::scene::ParseNffText(input, "scene.nff");
    // An error is fine; a scene must keep scene.h's promises.
    if (scene.ok()) rayfarm::fuzz::RequireValidScene(*scene);
    return 0;
}
