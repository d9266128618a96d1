#pragma once

#include <string>

#include "common/farm/bundle.h"
#include "common/scene/load_world.h"
#include "common/util/status.h"

namespace rayfarm::cli {

// The scene a render names: a scene file on disk (SDL or NFF, by `format`), or a bundle file
// (.rfb, farm/bundle_file.h) that holds a scene and its assets and carries its own format.
// Errors inside a bundle are prefixed with the bundle's path.

// For a render in this process.
Expected<scene::LoadedWorld> LoadRenderWorld(const std::string& path, scene::SceneFormat format);
// For a render on the farm: the bundle to ship and what the coordinator needs of the scene.
Expected<farm::FarmScene> ReadRenderFarmScene(const std::string& path, scene::SceneFormat format);

}  // namespace rayfarm::cli
