#include "common/scene/scene_counts.h"

#include <set>
#include <string>

namespace rayfarm::scene {

SceneCounts CountScene(const Scene& scene) {
    SceneCounts counts;
    counts.spheres = scene.spheres.size();
    for (const Mesh& m : scene.meshes) counts.triangles += m.indices.size() / 3;
    counts.cones = scene.cones.size();
    counts.planes = scene.planes.size();
    counts.lights = scene.lights.size();
    counts.materials = scene.materials.size();
    std::set<std::string> textures;
    for (const Material& m : scene.materials) {
        if (m.texture) textures.insert(m.texture->path);
    }
    counts.textures = textures.size();
    return counts;
}

}  // namespace rayfarm::scene
