#pragma once

#include <cstdint>

namespace rayfarm::render {

// Every kind of random decision in a render, by the id its numbers are hashed with
// (util::HashKeyOfPixel's `dimension`): one registry, so that no two decisions can share an
// id and so draw correlated numbers. A new decision gets a new value; never reuse one, and
// never change one, or every image changes.
enum class Decision : uint64_t {
    // The kernel benchmark's own rays (bench/ray_scenes.cpp), not a render's.
    kBenchPixelJitter = 0,
    kBenchDiffuse = 1000,     // a cosine-distributed bounce
    kBenchLightPoint = 1001,  // a point on the light sphere
    // Along a ray tree, hashed with the path that led there (Integrator's DecisionId).
    kLight = 1,  // a point on a spherical light, with the light's index
    kGloss = 2,
    kTranslucency = 3,
    // A camera sample's place in its sub-pixel cell (StratifiedSampler::PixelJitter).
    kPixelJitter = 0x70697865ULL,  // "pixe"
};

}  // namespace rayfarm::render
