#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "common/scene/load_scene.h"

namespace rayfarm::cli {

// The scene a verb reads: the positional `scene` argument and the flag that names its format
// when the extension does not.
struct SceneFlags {
    std::string path;
    std::string format;  // "sdl", "nff", or "": by the path's extension

    // The format to read `path` as (a bundle carries its own, farm/bundle_file.h).
    scene::SceneFormat Format() const;
};

// Declares `scene` (an existing file; `help` says which kinds the verb takes) and
// `formatFlag` (--format, or --scene-format where --format means something else) on `cmd`.
void AddSceneFlags(CLI::App& cmd, SceneFlags& scene, const std::string& help,
                   const std::string& formatFlag = "--format");

}  // namespace rayfarm::cli
