#include "common/farm/bundle.h"

#include <cstdio>

#include "common/net/hash.h"
#include "common/scene/file_source.h"

namespace rayfarm::farm {
namespace {

// A DiskFileSource that keeps the bytes it served, so the bundle holds exactly what the
// parser read (not a second read of files that might have changed meanwhile).
class RecordingFileSource : public scene::DiskFileSource {
public:
    Expected<std::string> Read(const std::string& resolved) override {
        Expected<std::string> bytes = DiskFileSource::Read(resolved);
        if (bytes.ok()) files_[resolved] = *bytes;
        return bytes;
    }
    std::map<std::string, std::string>& files() { return files_; }

private:
    std::map<std::string, std::string> files_;
};

}  // namespace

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

Expected<SceneBundle> BundleFromDisk(const std::string& path, scene::SceneFormat format) {
    RecordingFileSource files;
    Expected<scene::Scene> scene = scene::LoadScene(path, format, files);
    if (!scene.ok()) return scene.status();
    // BuildWorld reads exactly the material textures (by their resolved path); reading them
    // here records them without building a BVH the coordinator does not need.
    for (const scene::Material& m : scene->materials) {
        if (!m.texture) continue;
        Expected<std::string> bytes = files.Read(m.texture->path);
        if (!bytes.ok()) return bytes.status();
    }
    SceneBundle bundle;
    bundle.mainFile = files.Resolve("", path);
    bundle.format = format;
    bundle.files = std::move(files.files());
    if (bundle.files.count(bundle.mainFile) == 0) {
        return Status::Error(path + ": the parser did not read it through the file source");
    }
    return bundle;
}

}  // namespace rayfarm::farm
