#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/scene_flags.h"
#include "common/farm/bundle_file.h"

namespace rayfarm::cli {
namespace {

struct BundleFlags {
    SceneFlags scene;
    std::string output;
};

int RunBundle(const BundleFlags& flags) {
    // The extension is how `render` knows a bundle from a scene file.
    if (!farm::IsBundleFile(flags.output)) {
        std::fprintf(stderr, "rayfarm: error: %s: a scene bundle's name ends in %s\n",
                     flags.output.c_str(), farm::kBundleFileExtension);
        return kExitUsage;
    }
    if (farm::IsBundleFile(flags.scene.path)) {
        std::fprintf(stderr, "rayfarm: error: %s is a bundle already\n", flags.scene.path.c_str());
        return kExitUsage;
    }
    Expected<farm::SceneBundle> read = farm::BundleFromDisk(flags.scene.path, flags.scene.Format());
    if (!read) {
        std::fprintf(stderr, "%s\n", read.status().message().c_str());
        return kExitInput;
    }
    Expected<farm::SceneBundle> portable = farm::PortableBundle(*read);
    if (!portable) {
        std::fprintf(stderr, "rayfarm: error: %s\n", portable.status().message().c_str());
        return kExitInput;
    }
    const std::filesystem::path folder = std::filesystem::path(flags.output).parent_path();
    std::error_code ignored;
    if (!folder.empty() && !std::filesystem::is_directory(folder, ignored)) {
        std::fprintf(stderr, "rayfarm: error: %s: cannot write: the folder %s does not exist\n",
                     flags.output.c_str(), folder.string().c_str());
        return kExitWrite;
    }
    if (Status s = farm::WriteBundleFile(*portable, flags.output); !s.ok()) {
        std::fprintf(stderr, "rayfarm: error: %s\n", s.message().c_str());
        return kExitWrite;
    }
    size_t bytes = 0;
    for (const auto& [name, content] : portable->files) bytes += content.size();
    std::printf("wrote %s: %s and %zu more files, %zu bytes, bundle %s\n", flags.output.c_str(),
                portable->mainFile.c_str(), portable->files.size() - 1, bytes,
                farm::BundleHash(*portable).c_str());
    return 0;
}

}  // namespace

void RegisterBundleCommand(CLI::App& app, int& exitCode) {
    auto flags = std::make_shared<BundleFlags>();
    CLI::App* cmd = app.add_subcommand(
        "bundle",
        "Pack a scene and every file it reads (includes, meshes, textures) into one scene "
        "bundle, named relative to the scene's folder; rayfarm render renders it as it would "
        "the scene, on one machine or a farm. One file to copy to a cluster or a container");
    AddSceneFlags(*cmd, flags->scene, "scene file (.sdl or .nff)");
    cmd->add_option("-o,--output", flags->output, "the bundle to write (FILE.rfb)")->required();
    cmd->callback([flags, &exitCode] { exitCode = RunBundle(*flags); });
}

}  // namespace rayfarm::cli
