#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/geometry/vec.h"

namespace rayfarm::scene {

// A scene as its file describes it, in double precision and world space: what the SDL and NFF
// parsers produce and what BuildWorld (build_world.h) turns into something to trace. Every field
// here has been validated by the parser (finite, in range, references resolved). Every member has a
// default: GLM's default constructor leaves a vector uninitialised.

struct Camera {
    Vec3d eye{0, 0, 5};
    Vec3d lookAt{0, 0, 0};
    Vec3d up{0, 1, 0};  // need not be unit or perpendicular to the view; the renderer fixes it
    double verticalFovDegrees = 45;
};

// Settings a scene file may carry; the command line overrides each one.
struct ImageSettings {
    std::optional<int> width;         // pixels
    std::optional<int> height;        // pixels
    std::optional<int> samples;       // N for an NxN jittered grid per pixel
    std::optional<int> maxDepth;      // eye ray is depth 1
    std::optional<int> lightSamples;  // shadow rays per light per camera sample
};

enum class TextureWrap { kRepeat, kClamp };

// An image file used as a texture; the bytes are read through the FileSource at build time.
struct TextureRef {
    std::string path;  // as resolved by the FileSource (relative to the including file)
    TextureWrap wrap = TextureWrap::kRepeat;
    Vec2d scale{1, 1};   // uv multiplier (plane mapping: world units per texture repeat)
    Vec2d offset{0, 0};  // added to uv after scaling
};

struct Material {
    std::string name;
    Vec3d ka{0.1, 0.1, 0.1};  // ambient reflectance
    Vec3d kd{0.7, 0.7, 0.7};  // diffuse reflectance
    Vec3d ks{0.0, 0.0, 0.0};  // specular (highlight) reflectance
    double phongExponent = 32;
    Vec3d reflectivity{0, 0, 0};  // weight of the (glossy) mirror reflection
    Vec3d transparency{0, 0, 0};  // weight of the (translucent) refraction; lightens shadows
    double ior = 1.5;             // index of refraction; matters only where transparency > 0
    double gloss = 0;             // width (radians, roughly) of the reflection lobe; 0 = mirror
    double translucency = 0;      // width of the refraction lobe; 0 = clear
    bool twoSided = true;         // shade back faces with the flipped normal
    std::optional<TextureRef> texture;  // modulates ambient and diffuse only
};

// A spherical light; radius 0 is an exact point light.
struct Light {
    Vec3d center{0, 0, 0};
    double radius = 0;
    Vec3d intensity{1, 1, 1};  // Ip: colour times intensity
};

struct Sphere {
    Vec3d center{0, 0, 0};
    double radius = 1;
    uint32_t material = 0;  // index into Scene::materials
};

// An infinite plane through `point` with unit `normal`. Textures map with axes `uAxis`
// and `vAxis` (perpendicular to the normal, chosen by the parser if not given).
struct Plane {
    Vec3d point{0, 0, 0};
    Vec3d normal{0, 1, 0};
    Vec3d uAxis{1, 0, 0};
    Vec3d vAxis{0, 0, -1};  // cross(normal, uAxis)
    uint32_t material = 0;
};

// A triangle mesh in world space (transforms already applied). Standalone SDL triangles
// become meshes of one triangle. `normals` and `uvs` are empty or one per position.
struct Mesh {
    std::string name;  // file or "triangle" for diagnostics
    std::vector<Vec3d> positions;
    std::vector<Vec3d> normals;
    std::vector<Vec2d> uvs;
    std::vector<uint32_t> indices;  // three per triangle, into positions/normals/uvs
    uint32_t material = 0;
};

// An open truncated cone between two end caps (NFF `c`); a cylinder has equal radii.
struct Cone {
    Vec3d base{0, 0, 0};
    double baseRadius = 1;
    Vec3d apex{0, 1, 0};
    double apexRadius = 1;
    uint32_t material = 0;
};

struct Scene {
    std::string sourceName;  // the top-level file, for metadata and messages
    Camera camera;
    ImageSettings image;
    Vec3d background{0, 0, 0};
    Vec3d ambient{0.1, 0.1, 0.1};  // Ia
    std::vector<Material> materials;
    std::vector<Light> lights;
    std::vector<Sphere> spheres;
    std::vector<Plane> planes;
    std::vector<Mesh> meshes;
    std::vector<Cone> cones;
};

}  // namespace rayfarm::scene
