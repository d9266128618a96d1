#include "common/farm/bundle.h"

#include <cstdio>
#include <utility>

#include "common/net/hash.h"
#include "common/scene/file_source.h"

namespace rayfarm::farm {

std::string BundleHash(const SceneBundle& bundle) {
    net::Fnv1a64 hash;
    hash.UpdateField(bundle.format == scene::SceneFormat::kNff ? "nff" : "sdl");
    hash.UpdateField(bundle.mainFile);
    for (const auto& [name, bytes] : bundle.files) {  // std::map: name order
        hash.UpdateField(name);
        hash.UpdateField(bytes);
    }
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash.digest()));
    return std::string(hex, 16);
}

Expected<FarmScene> ParseFarmScene(const std::string& path, scene::SceneFormat format,
                                   scene::FileSource& files) {
    Expected<scene::Scene> scene = scene::LoadScene(path, format, files);
    if (!scene.ok()) return scene.status();
    // BuildWorld reads exactly the material textures (by their resolved path). Reading them
    // here makes sure the bundle holds them without building a BVH the coordinator does not
    // need (from a recording source, the parser has read them already).
    for (const scene::Material& m : scene->materials) {
        if (!m.texture) continue;
        Expected<std::string> bytes = files.Read(m.texture->path);
        if (!bytes.ok()) return bytes.status();
    }
    FarmScene parsed;
    parsed.image = scene->image;
    parsed.counts = scene::CountScene(*scene);
    return parsed;
}

Expected<FarmScene> ReadFarmScene(const std::string& path, scene::SceneFormat format) {
    scene::RecordingFileSource files;
    Expected<FarmScene> read = ParseFarmScene(path, format, files);
    if (!read.ok()) return read.status();
    read->bundle.mainFile = files.Resolve("", path);
    read->bundle.format = format;
    read->bundle.files = files.TakeRecorded();
    if (read->bundle.files.count(read->bundle.mainFile) == 0) {
        return Status::Error(path + ": the parser did not read it through the file source");
    }
    return read;
}

Expected<SceneBundle> BundleFromDisk(const std::string& path, scene::SceneFormat format) {
    Expected<FarmScene> read = ReadFarmScene(path, format);
    if (!read.ok()) return read.status();
    return std::move(read->bundle);
}

}  // namespace rayfarm::farm
