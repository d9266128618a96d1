#pragma once

#include <vector>

#include "common/render/camera.h"
#include "common/render/geometry.h"
#include "common/render/texture.h"

namespace rayfarm::render {

// A material in the form the integrator reads, with flags for the features it uses so that
// a scene pays only for what it has.
struct MaterialData {
    Color ka{0.0f}, kd{0.7f}, ks{0.0f};  // GLM leaves vectors uninitialised by default
    float phongExponent = 0;
    Color reflectivity{0.0f};
    Color transparency{0.0f};
    float ior = 1;
    float gloss = 0;
    float translucency = 0;
    bool twoSided = true;
    int texture = -1;  // index into World::textures
    TextureWrap wrap = TextureWrap::kRepeat;
    Vec2 textureScale{1, 1};
    Vec2 textureOffset{0, 0};

    bool reflects() const { return reflectivity != Color(0.0f); }
    bool transmits() const { return transparency != Color(0.0f); }
};

struct LightData {
    Vec3 center{0.0f};  // render space
    float radius = 0;
    Color intensity{1.0f};
};

// A scene made ready to trace: single precision, in *render space*, where the camera's eye is
// the origin. Moving the origin to the eye (in double precision, once) keeps float precision
// where the image needs it, so a scene far from the world origin renders like one near it.
// The tracer knows no file format: the scene library builds a World from a parsed scene
// (scene/build_world.h), the arrow running scene -> render, never back.
struct World {
    Geometry geometry;  // everything; its Occluded sees opaque surfaces only
    // The primitives whose material lets light through, again: shadow rays that no opaque
    // surface blocks walk through these alone.
    Geometry seeThrough;
    std::vector<MaterialData> materials;
    std::vector<Texture> textures;
    std::vector<LightData> lights;
    Color background{0.0f};
    Color ambient{0.0f};
    CameraDescription camera;          // in render space: eye at the origin
    Vec3d renderFromWorldOffset{0.0};  // world position of the render-space origin

    World() = default;
    World(World&&) = default;
    World& operator=(World&&) = default;
};

// The geometry's figures with the see-through tree's memory and build time added in.
GeometryStats WorldGeometryStats(const World& world);

}  // namespace rayfarm::render
