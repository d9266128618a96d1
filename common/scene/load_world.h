#pragma once

#include <string>

#include "common/render/world.h"
#include "common/scene/file_source.h"
#include "common/scene/load_scene.h"
#include "common/scene/scene.h"
#include "common/util/status.h"

namespace rayfarm::scene {

// A scene file made ready to trace.
struct LoadedWorld {
    render::World world;
    ImageSettings image;  // the settings the file carries; the command line overrides each
};

// Reads and parses a scene file through `files`, then builds its world (BuildWorld): the one
// way from a file to something to trace, for a local render, the trade study and a farm worker
// alike. The parsed scene is dropped once built, so it does not live on beside the world while
// it renders. Parse errors carry file:line:column; build errors read "<scene file>: error: "
// followed by what BuildWorld said (the asset or primitive that failed).
Expected<LoadedWorld> LoadWorld(const std::string& path, SceneFormat format, FileSource& files);

}  // namespace rayfarm::scene
