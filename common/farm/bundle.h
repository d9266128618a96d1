#pragma once

#include <map>
#include <string>

#include "common/scene/file_source.h"
#include "common/scene/load_scene.h"
#include "common/scene/scene.h"
#include "common/scene/scene_counts.h"
#include "common/util/status.h"

namespace rayfarm::farm {

// The scene and every asset it references, by resolved name: what the coordinator ships.
// Workers cache bundles by content hash (BundleHash), so a farm that renders the same scene
// twice ships it once.
struct SceneBundle {
    std::string mainFile;  // resolved name of the top-level scene file
    scene::SceneFormat format = scene::SceneFormat::kSdl;
    std::map<std::string, std::string> files;  // resolved name -> bytes (includes mainFile)
};

// The content hash of a bundle as 16 lower-case hex digits: FNV-1a 64 over the format, the
// main file's name and every (name, bytes) pair in name order, each length-prefixed.
std::string BundleHash(const SceneBundle& bundle);

// A scene read from disk once for a farm render: the bundle to ship, and what the coordinator
// itself needs of the parsed scene, its image settings and its figures. The coordinator builds
// no world and no BVH; its workers do.
struct FarmScene {
    SceneBundle bundle;
    scene::ImageSettings image;  // the settings the file carries
    scene::SceneCounts counts;
};

// Parses the scene once through a recording file source, which reads each file from disk
// once: the bundle holds the scene file, its includes and meshes (read by the parser) and the
// texture of every material (what BuildWorld reads). Errors are the parser's, or name the
// texture that cannot be read.
Expected<FarmScene> ReadFarmScene(const std::string& path, scene::SceneFormat format);
// The scene parsed from `files` (and the textures its materials name, read through them):
// the image settings and counts of a FarmScene, without its bundle.
Expected<FarmScene> ParseFarmScene(const std::string& path, scene::SceneFormat format,
                                   scene::FileSource& files);
// ReadFarmScene's bundle alone.
Expected<SceneBundle> BundleFromDisk(const std::string& path, scene::SceneFormat format);

}  // namespace rayfarm::farm
