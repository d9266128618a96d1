#pragma once

#include <string>

#include "common/farm/bundle.h"
#include "common/util/status.h"

namespace rayfarm::farm {

// A scene bundle as one file (`rayfarm bundle SCENE -o scene.rfb`): the scene and every asset
// it reads, as a farm ships them, so that a deploy copies one file (a Kubernetes ConfigMap
// or Secret, a Slurm job's shared folder) instead of a folder tree whose names must survive.
// `rayfarm render scene.rfb` renders it, on one machine or a farm.
//
// The file is the line "rayfarm bundle 1\n" and then the wire's Bundle message (protobuf),
// whose content hash (BundleHash) is checked on reading: a file cut short, changed or of
// another kind is refused, never half-read. Files are named relative to the scene file's
// folder (PortableBundle), so a bundle carries no path of the machine that made it.
inline constexpr char kBundleFileExtension[] = ".rfb";

// True when `path` names a bundle file (by its extension).
bool IsBundleFile(const std::string& path);

// The bundle with every file renamed relative to the main file's folder: "scenes/a.sdl" and
// "scenes/textures/t.png" become "a.sdl" and "textures/t.png" (a file outside the folder
// keeps a "../" name). Errors when the scene, parsed from the renamed files, does not find
// them all: it names a file by an absolute path, which a portable bundle cannot keep.
Expected<SceneBundle> PortableBundle(const SceneBundle& bundle);

// Writes the bundle file atomically (a temporary beside it, then renamed): a failed write
// leaves no file, and never a part of one. Errors name `path`.
Status WriteBundleFile(const SceneBundle& bundle, const std::string& path);

// Reads and checks a bundle file: the first line, a size within the wire's message limit,
// the message, the names (no file twice, the main file present) and the hash. Errors name
// `path` and say what is wrong.
Expected<SceneBundle> ReadBundleFile(const std::string& path);

// What a farm render needs of a bundle, as ReadFarmScene gives it for a scene on disk: the
// scene parsed from the bundle's files, its image settings and counts. Errors are the
// parser's, or name a texture the bundle lacks.
Expected<FarmScene> FarmSceneOf(SceneBundle bundle);

}  // namespace rayfarm::farm
