#include "cli/scene_input.h"

#include "common/farm/bundle_file.h"
#include "common/scene/file_source.h"

namespace rayfarm::cli {
namespace {

Status InBundle(const std::string& path, const Status& status) {
    return Status::Error(path + ": " + status.message());
}

}  // namespace

Expected<scene::LoadedWorld> LoadRenderWorld(const std::string& path, scene::SceneFormat format) {
    if (!farm::IsBundleFile(path)) {
        scene::DiskFileSource files;
        return scene::LoadWorld(path, format, files);
    }
    Expected<farm::SceneBundle> bundle = farm::ReadBundleFile(path);
    if (!bundle.ok()) return bundle.status();
    scene::MemoryFileSource files(bundle->files);
    Expected<scene::LoadedWorld> loaded = scene::LoadWorld(bundle->mainFile, bundle->format, files);
    if (!loaded.ok()) return InBundle(path, loaded.status());
    return loaded;
}

Expected<farm::FarmScene> ReadRenderFarmScene(const std::string& path, scene::SceneFormat format) {
    if (!farm::IsBundleFile(path)) return farm::ReadFarmScene(path, format);
    Expected<farm::SceneBundle> bundle = farm::ReadBundleFile(path);
    if (!bundle.ok()) return bundle.status();
    Expected<farm::FarmScene> read = farm::FarmSceneOf(std::move(*bundle));
    if (!read.ok()) return InBundle(path, read.status());
    return read;
}

}  // namespace rayfarm::cli
