#include "common/scene/load_scene.h"

#include <filesystem>

#include "common/scene/nff_parser.h"
#include "common/scene/sdl_parser.h"

namespace rayfarm::scene {

SceneFormat FormatFromPath(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".nff" ? SceneFormat::kNff : SceneFormat::kSdl;
}

Expected<SceneFormat> ParseFormatName(const std::string& name) {
    if (name == "sdl") return SceneFormat::kSdl;
    if (name == "nff") return SceneFormat::kNff;
    return Status::Error("unknown scene format '" + name + "' (use sdl or nff)");
}

namespace {

bool IsDefaultCamera(const Camera& camera) {
    const Camera defaults;
    return camera.eye == defaults.eye && camera.lookAt == defaults.lookAt &&
           camera.up == defaults.up && camera.verticalFovDegrees == defaults.verticalFovDegrees;
}

}  // namespace

Status CheckSomethingToRender(const Scene& scene, const std::string& path) {
    if (!scene.spheres.empty() || !scene.planes.empty() || !scene.meshes.empty() ||
        !scene.cones.empty()) {
        return Status::Ok();
    }
    return Status::Error(path +
                         ": error: the scene has no objects (no sphere, plane, triangle, "
                         "mesh or cone)" +
                         (IsDefaultCamera(scene.camera) ? " and no camera" : "") +
                         ": nothing to render");
}

Expected<Scene> LoadScene(const std::string& path, SceneFormat format, FileSource& files) {
    const std::string resolved = files.Resolve("", path);
    Expected<Scene> scene =
        format == SceneFormat::kNff ? ParseNffFile(resolved, files) : ParseSdlFile(resolved, files);
    if (!scene) return scene;
    RAYFARM_RETURN_IF_ERROR(CheckSomethingToRender(*scene, resolved));
    return scene;
}

}  // namespace rayfarm::scene
