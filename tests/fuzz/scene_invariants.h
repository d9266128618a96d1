#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

#include "common/scene/scene.h"
#include "common/settings/setting_table.h"

namespace rayfarm::fuzz {

// What scene.h promises of every parsed scene and the renderer relies on without checking
// again: numbers finite, sizes positive, every material and vertex index in range. A fuzzer
// calls this on whatever parses; a broken promise aborts (a finding) with the reason.
inline void Require(bool holds, const std::string& what) {
    if (holds) return;
    std::fprintf(stderr, "parsed scene breaks its contract: %s\n", what.c_str());
    std::abort();
}

inline bool Finite(const Vec3d& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
inline bool Finite(const Vec2d& v) { return std::isfinite(v.x) && std::isfinite(v.y); }

inline void RequireValidMesh(const scene::Mesh& mesh) {
    Require(mesh.indices.size() % 3 == 0, "mesh index count");
    Require(mesh.normals.empty() || mesh.normals.size() == mesh.positions.size(), "normal count");
    Require(mesh.uvs.empty() || mesh.uvs.size() == mesh.positions.size(), "uv count");
    for (uint32_t index : mesh.indices) Require(index < mesh.positions.size(), "vertex index");
    for (const Vec3d& p : mesh.positions) Require(Finite(p), "vertex position finite");
    for (const Vec3d& n : mesh.normals) Require(Finite(n), "vertex normal finite");
    for (const Vec2d& uv : mesh.uvs) Require(Finite(uv), "vertex uv finite");
}

inline void RequireValidScene(const scene::Scene& s) {
    const size_t materialCount = s.materials.size();
    auto requireMaterial = [&](uint32_t m) { Require(m < materialCount, "material index"); };
    Require(Finite(s.camera.eye) && Finite(s.camera.lookAt) && Finite(s.camera.up), "camera");
    Require(std::isfinite(s.camera.verticalFovDegrees), "camera fov");
    // The limits the command line and the farm hold each setting to (a max depth of 0 renders
    // black, so it is not refused).
    const std::pair<const std::optional<int>*, const settings::Setting<int>*> image[] = {
        {&s.image.width, &settings::kWidth},
        {&s.image.height, &settings::kHeight},
        {&s.image.samples, &settings::kSamplesPerAxis},
        {&s.image.maxDepth, &settings::kMaxDepth},
        {&s.image.lightSamples, &settings::kLightSamples}};
    for (const auto& [value, setting] : image) {
        Require(!value->has_value() || setting->Admits(**value),
                std::string("image ") + setting->sceneKey + " within the settings table's limits");
    }
    Require(Finite(s.background) && Finite(s.ambient), "background and ambient");
    for (const scene::Material& m : s.materials) {
        Require(Finite(m.ka) && Finite(m.kd) && Finite(m.ks) && Finite(m.reflectivity) &&
                    Finite(m.transparency),
                "material colours finite");
        Require(std::isfinite(m.phongExponent) && std::isfinite(m.ior) && std::isfinite(m.gloss) &&
                    std::isfinite(m.translucency),
                "material numbers finite");
        if (m.texture) {
            Require(Finite(m.texture->scale) && Finite(m.texture->offset), "texture mapping");
        }
    }
    for (const scene::Light& l : s.lights) {
        Require(Finite(l.center) && Finite(l.intensity), "light finite");
        Require(std::isfinite(l.radius) && l.radius >= 0, "light radius");
    }
    for (const scene::Sphere& sphere : s.spheres) {
        Require(Finite(sphere.center), "sphere centre finite");
        Require(std::isfinite(sphere.radius) && sphere.radius > 0, "sphere radius");
        requireMaterial(sphere.material);
    }
    for (const scene::Plane& p : s.planes) {
        Require(Finite(p.point) && Finite(p.normal) && Finite(p.uAxis) && Finite(p.vAxis),
                "plane finite");
        requireMaterial(p.material);
    }
    for (const scene::Mesh& mesh : s.meshes) {
        RequireValidMesh(mesh);
        requireMaterial(mesh.material);
    }
    for (const scene::Cone& c : s.cones) {
        Require(Finite(c.base) && Finite(c.apex), "cone finite");
        Require(std::isfinite(c.baseRadius) && c.baseRadius >= 0 && std::isfinite(c.apexRadius) &&
                    c.apexRadius >= 0,
                "cone radii");
        requireMaterial(c.material);
    }
}

}  // namespace rayfarm::fuzz
