#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/scene_flags.h"
#include "common/scene/load_scene.h"
#include "common/scene/sdl_writer.h"

namespace rayfarm::cli {
namespace {

struct ConvertFlags {
    SceneFlags input;
    std::string output;
};

namespace fs = std::filesystem;

// The scene's texture paths as seen from the folder the SDL is written to: the parser stored
// them resolved (relative to the current folder), and the written file resolves them
// relative to itself.
void MakeAssetPathsRelativeTo(const fs::path& outputFolder, scene::Scene& scene) {
    const fs::path base = fs::absolute(outputFolder).lexically_normal();
    for (scene::Material& m : scene.materials) {
        if (!m.texture) continue;
        const fs::path asset = fs::absolute(m.texture->path).lexically_normal();
        const fs::path relative = asset.lexically_relative(base);
        m.texture->path = relative.empty() ? asset.string() : relative.generic_string();
    }
}

// Why `output` cannot be written, saying which folder is missing when one is.
std::string WriteFailure(const std::string& output, int error) {
    const fs::path folder = fs::absolute(output).parent_path();
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) {
        return output + ": cannot write: the folder " + fs::path(output).parent_path().string() +
               " does not exist";
    }
    return output + ": cannot write: " + std::strerror(error != 0 ? error : EIO);
}

int RunConvert(const ConvertFlags& flags) {
    scene::DiskFileSource files;
    Expected<scene::Scene> loaded = scene::LoadScene(flags.input.path, flags.input.Format(), files);
    if (!loaded) {
        std::fprintf(stderr, "%s\n", loaded.status().message().c_str());
        return kExitInput;
    }
    const fs::path outputFolder = fs::path(flags.output).parent_path();
    MakeAssetPathsRelativeTo(outputFolder.empty() ? fs::path(".") : outputFolder, *loaded);
    // Written to a temporary name first so a failure never leaves half a scene behind.
    const std::string temporary = flags.output + ".partial";
    {
        errno = 0;
        std::ofstream out(temporary);
        scene::WriteSdl(*loaded, out);
        out.close();
        if (!out) {
            const int error = errno;
            std::fprintf(stderr, "rayfarm: error: %s\n", WriteFailure(flags.output, error).c_str());
            std::remove(temporary.c_str());
            return kExitWrite;
        }
    }
    if (std::rename(temporary.c_str(), flags.output.c_str()) != 0) {
        const int error = errno;
        std::fprintf(stderr, "rayfarm: error: %s\n", WriteFailure(flags.output, error).c_str());
        std::remove(temporary.c_str());
        return kExitWrite;
    }
    return 0;
}

}  // namespace

void RegisterConvertCommand(CLI::App& app, int& exitCode) {
    auto flags = std::make_shared<ConvertFlags>();
    CLI::App* cmd = app.add_subcommand("convert", "Convert a scene (e.g. NFF) to editable SDL");
    AddSceneFlags(*cmd, flags->input, "scene file (.nff or .sdl)");
    cmd->add_option("-o,--output", flags->output, "SDL file to write")->required();
    cmd->callback([flags, &exitCode] { exitCode = RunConvert(*flags); });
}

}  // namespace rayfarm::cli
