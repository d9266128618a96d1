#include <cstdio>
#include <fstream>
#include <memory>

#include "common/scene/load_scene.h"
#include "common/scene/sdl_writer.h"
#include "cli/commands.h"

namespace rayfarm::cli {
namespace {

struct ConvertFlags {
    std::string input, output, format;
};

int RunConvert(const ConvertFlags& flags) {
    scene::SceneFormat format = scene::FormatFromPath(flags.input);
    if (!flags.format.empty()) format = *scene::ParseFormatName(flags.format);
    scene::DiskFileSource files;
    Expected<scene::Scene> loaded = scene::LoadScene(flags.input, format, files);
    if (!loaded) {
        std::fprintf(stderr, "%s\n", loaded.status().message().c_str());
        return 2;
    }
    // Written to a temporary name first so a failure never leaves half a scene behind.
    const std::string temporary = flags.output + ".partial";
    {
        std::ofstream out(temporary);
        scene::WriteSdl(*loaded, out);
        if (!out) {
            std::fprintf(stderr, "rayfarm: error: %s: cannot write\n", flags.output.c_str());
            std::remove(temporary.c_str());
            return 1;
        }
    }
    if (std::rename(temporary.c_str(), flags.output.c_str()) != 0) {
        std::fprintf(stderr, "rayfarm: error: %s: cannot write\n", flags.output.c_str());
        std::remove(temporary.c_str());
        return 1;
    }
    return 0;
}

}  // namespace

void RegisterConvertCommand(CLI::App& app, int& exitCode) {
    auto flags = std::make_shared<ConvertFlags>();
    CLI::App* cmd = app.add_subcommand("convert", "Convert a scene (e.g. NFF) to editable SDL");
    cmd->add_option("input", flags->input, "scene file (.nff or .sdl)")->required()->check(CLI::ExistingFile);
    cmd->add_option("-o,--output", flags->output, "SDL file to write")->required();
    cmd->add_option("--format", flags->format, "input format: sdl or nff (default: by extension)")
        ->check(CLI::IsMember({"sdl", "nff"}));
    cmd->callback([flags, &exitCode] { exitCode = RunConvert(*flags); });
}

}  // namespace rayfarm::cli
