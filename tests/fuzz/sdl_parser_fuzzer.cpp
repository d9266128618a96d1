// libFuzzer target: arbitrary bytes as an SDL scene, parsed the way a farm worker parses the
// scene bundle it was sent (every file from memory). A scene that parses must keep scene.h's
// promises and survive the round trip the SDL writer promises: its output parses again.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>

#include "common/scene/file_source.h"
#include "common/scene/sdl_parser.h"
#include "common/scene/sdl_writer.h"
#include "tests/fuzz/scene_invariants.h"

namespace {

using rayfarm::scene::MemoryFileSource;

// The input is scene.sdl; beside it, the files the seed scenes name, so that the fuzzer
// reaches includes (of SDL and of NFF, and of scene.sdl itself: a cycle), meshes and
// textures. Texture bytes are not decoded by the parser, so any content does.
std::map<std::string, std::string> Bundle(const std::string& input) {
    const std::string quadObj =
        "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nvt 0 0\nvt 1 0\n"
        "vt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n";
    return {
        {"scene.sdl", input},
        {"sub/materials.sdl", "material red { kd 0.8 0.1 0.1 }\n"},
        {"sub/quad.obj", quadObj},
        {"../models/bunny.obj", quadObj},
        {"../textures/checker.png", "texture bytes"},
        {"../textures/stripes.png", "texture bytes"},
        {"spd.nff",
         "v\nfrom 0 -10 2\nat 0 0 1\nup 0 0 1\nangle 40\nhither 0.5\n"
         "resolution 32 24\nb 0.1 0.2 0.3\nl 5 5 10\nf 1 0.5 0.25 0.8 0.2 50 0 0\n"
         "s 2 0 1 0.75\np 3\n0 0 0\n1 0 0\n0 1 0\n"},
    };
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string input(reinterpret_cast<const char*>(data), size);
    MemoryFileSource files(Bundle(input));
    auto scene = rayfarm::scene::ParseSdlText(input, "scene.sdl", files);
    if (!scene.ok()) return 0;
    rayfarm::fuzz::RequireValidScene(*scene);

    std::ostringstream written;
    rayfarm::scene::WriteSdl(*scene, written);
    MemoryFileSource writtenFiles(Bundle(written.str()));
    auto reread = rayfarm::scene::ParseSdlText(written.str(), "scene.sdl", writtenFiles);
    if (!reread.ok()) {
        // The writer's promise is broken: say what it wrote and why that does not parse.
        std::fprintf(stderr, "written SDL does not parse: %s\n--- written ---\n%s\n",
                     reread.status().message().c_str(), written.str().c_str());
        std::abort();
    }
    return 0;
}
