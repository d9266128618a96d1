#pragma once

#include <cstddef>

#include "common/scene/scene.h"

namespace rayfarm::scene {

// How much a parsed scene holds. A farm's coordinator builds no world and no BVH (its workers
// do), so these figures are what its closing summary reports of the scene.
struct SceneCounts {
    size_t spheres = 0;
    size_t triangles = 0;  // of every mesh
    size_t cones = 0;
    size_t planes = 0;
    size_t lights = 0;
    size_t materials = 0;
    size_t textures = 0;  // distinct image files the materials name

    // Spheres, triangles and cones: what a BVH would be built over (planes stay outside it).
    size_t bounded() const { return spheres + triangles + cones; }
};

SceneCounts CountScene(const Scene& scene);

}  // namespace rayfarm::scene
