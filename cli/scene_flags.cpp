#include "cli/scene_flags.h"

namespace rayfarm::cli {

scene::SceneFormat SceneFlags::Format() const {
    // The flag's check (AddSceneFlags) admits only names ParseFormatName knows.
    return format.empty() ? scene::FormatFromPath(path) : *scene::ParseFormatName(format);
}

void AddSceneFlags(CLI::App& cmd, SceneFlags& scene, const std::string& help,
                   const std::string& formatFlag) {
    cmd.add_option("scene", scene.path, help)->required()->check(CLI::ExistingFile);
    cmd.add_option(formatFlag, scene.format, "scene format: sdl or nff (default: by extension)")
        ->check(CLI::IsMember({"sdl", "nff"}));
}

}  // namespace rayfarm::cli
