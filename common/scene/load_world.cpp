#include "common/scene/load_world.h"

#include <utility>

#include "common/scene/build_world.h"

namespace rayfarm::scene {

Expected<LoadedWorld> LoadWorld(const std::string& path, SceneFormat format, FileSource& files) {
    Expected<Scene> scene = LoadScene(path, format, files);
    if (!scene) return scene.status();
    Expected<render::World> world = BuildWorld(*scene, files);
    if (!world) {
        return Status::Error(files.Resolve("", path) + ": error: " + world.status().message());
    }
    LoadedWorld loaded;
    loaded.world = std::move(*world);
    loaded.image = scene->image;
    return loaded;
}

}  // namespace rayfarm::scene
