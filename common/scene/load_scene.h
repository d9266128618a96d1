#pragma once

#include <string>

#include "common/scene/file_source.h"
#include "common/scene/scene.h"
#include "common/util/status.h"

namespace rayfarm::scene {

enum class SceneFormat { kSdl, kNff };

// The format a path's extension names: .nff is NFF, anything else SDL.
SceneFormat FormatFromPath(const std::string& path);
// Parses "sdl" or "nff"; errors name the bad value.
Expected<SceneFormat> ParseFormatName(const std::string& name);

// An error naming `path` when the scene holds no object: an empty file (or one of comments
// only) would otherwise render a black image and exit 0.
Status CheckSomethingToRender(const Scene& scene, const std::string& path);

// Reads and parses a scene file of either format through `files` (the disk for a local
// render, a shipped bundle on a farm worker). Errors carry file:line:column; a scene with
// nothing in it is an error too (CheckSomethingToRender).
Expected<Scene> LoadScene(const std::string& path, SceneFormat format, FileSource& files);

}  // namespace rayfarm::scene
