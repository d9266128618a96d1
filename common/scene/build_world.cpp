#include "common/scene/build_world.h"

#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/image/image.h"

namespace rayfarm::scene {
namespace {

using render::MaterialData;
using render::World;

Vec3 ToRender(const Vec3d& worldPoint, const Vec3d& origin) { return Vec3(worldPoint - origin); }

bool Finite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// The parser rejects numbers beyond the float range, but a difference of two of them (a point
// relative to the eye) can still overflow single precision; no infinity may reach the tracer.
Status CheckFinite(bool finite, const std::string& what) {
    if (finite) return Status::Ok();
    return Status::Error(what + ": its position relative to the camera overflows single precision");
}

std::string Nth(const char* kind, size_t index) { return kind + (" " + std::to_string(index + 1)); }

render::TextureWrap ToRender(TextureWrap wrap) {
    return wrap == TextureWrap::kClamp ? render::TextureWrap::kClamp : render::TextureWrap::kRepeat;
}

// The camera in render space: the eye is the origin, so what remains is where it looks.
render::CameraDescription ToRender(const Camera& camera, const Vec3d& origin) {
    render::CameraDescription view;
    view.lookAt = camera.lookAt - origin;
    view.up = camera.up;
    view.verticalFovDegrees = camera.verticalFovDegrees;
    return view;
}

}  // namespace

Expected<render::Texture> DecodeTexture(const std::string& bytes, const std::string& name) {
    Expected<image::Image> decoded = image::DecodeImage(bytes, name);
    if (!decoded) return decoded.status();
    image::Image& img = *decoded;
    return render::Texture::FromTexels(img.width, img.height, std::move(img.pixels));
}

namespace {

// The material in the integrator's form; a texture is decoded on its first use and shared by
// every material that names the same file (`textureByPath`).
Expected<MaterialData> ToRender(const Material& m, FileSource& files, World& world,
                                std::map<std::string, int>& textureByPath) {
    MaterialData d;
    d.ka = Color(m.ka);
    d.kd = Color(m.kd);
    d.ks = Color(m.ks);
    d.phongExponent = float(m.phongExponent);
    d.reflectivity = Color(m.reflectivity);
    d.transparency = Color(m.transparency);
    d.ior = float(m.ior);
    d.gloss = float(m.gloss);
    d.translucency = float(m.translucency);
    d.twoSided = m.twoSided;
    if (!m.texture) return d;
    auto it = textureByPath.find(m.texture->path);
    if (it == textureByPath.end()) {
        Expected<std::string> bytes = files.Read(m.texture->path);
        if (!bytes) return bytes.status();
        Expected<render::Texture> texture = DecodeTexture(*bytes, m.texture->path);
        if (!texture) return texture.status();
        world.textures.push_back(std::move(*texture));
        it = textureByPath.emplace(m.texture->path, int(world.textures.size()) - 1).first;
    }
    d.texture = it->second;
    d.wrap = ToRender(m.texture->wrap);
    d.textureScale = Vec2(m.texture->scale);
    d.textureOffset = Vec2(m.texture->offset);
    return d;
}

Status AddMaterials(const Scene& scene, FileSource& files, World& world) {
    std::map<std::string, int> textureByPath;
    for (const Material& m : scene.materials) {
        Expected<MaterialData> d = ToRender(m, files, world, textureByPath);
        if (!d) return d.status();
        world.materials.push_back(*d);
    }
    if (world.materials.empty()) world.materials.push_back(MaterialData{});
    return Status::Ok();
}

Status AddLights(const Scene& scene, const Vec3d& origin, World& world) {
    for (size_t i = 0; i < scene.lights.size(); ++i) {
        const Light& l = scene.lights[i];
        const render::LightData light{ToRender(l.center, origin), float(l.radius),
                                      Color(l.intensity)};
        RAYFARM_RETURN_IF_ERROR(CheckFinite(Finite(light.center), Nth("light", i)));
        world.lights.push_back(light);
    }
    return Status::Ok();
}

// Puts each primitive into the world's geometry, and a see-through one into `seeThrough` too,
// in render space. Primitives are added kind by kind in the scene's order: their ids (which
// break ties between equal hits) depend on it.
class ShapeAdder {
public:
    ShapeAdder(World& world, const Vec3d& origin, const std::vector<bool>& seeThroughByMaterial)
        : world_(world), origin_(origin), seeThroughByMaterial_(seeThroughByMaterial) {}

    bool anySeeThrough() const { return anySeeThrough_; }

    Status AddSpheres(const std::vector<Sphere>& spheres) {
        for (size_t i = 0; i < spheres.size(); ++i) {
            const Sphere& s = spheres[i];
            const Vec3 center = ToRender(s.center, origin_);
            RAYFARM_RETURN_IF_ERROR(CheckFinite(Finite(center), Nth("sphere", i)));
            world_.geometry.AddSphere(center, float(s.radius), s.material);
            if (SeeThrough(s.material)) {
                world_.seeThrough.AddSphere(center, float(s.radius), s.material);
            }
        }
        return Status::Ok();
    }

    Status AddPlanes(const std::vector<Plane>& planes) {
        for (size_t i = 0; i < planes.size(); ++i) {
            const Plane& p = planes[i];
            const Vec3 point = ToRender(p.point, origin_);
            RAYFARM_RETURN_IF_ERROR(CheckFinite(Finite(point), Nth("plane", i)));
            world_.geometry.AddPlane(point, Vec3(p.normal), Vec3(p.uAxis), Vec3(p.vAxis),
                                     p.material);
            if (SeeThrough(p.material)) {
                world_.seeThrough.AddPlane(point, Vec3(p.normal), Vec3(p.uAxis), Vec3(p.vAxis),
                                           p.material);
            }
        }
        return Status::Ok();
    }

    Status AddMeshes(const std::vector<Mesh>& meshes) {
        for (const Mesh& m : meshes) {
            std::vector<Vec3> positions, normals;
            std::vector<Vec2> uvs;
            positions.reserve(m.positions.size());
            for (const Vec3d& p : m.positions) positions.push_back(ToRender(p, origin_));
            bool finite = true;
            for (const Vec3& p : positions) finite = finite && Finite(p);
            RAYFARM_RETURN_IF_ERROR(CheckFinite(finite, "mesh '" + m.name + "'"));
            for (const Vec3d& n : m.normals) normals.push_back(Vec3(n));
            for (const Vec2d& uv : m.uvs) uvs.push_back(Vec2(uv));
            if (SeeThrough(m.material)) {
                world_.seeThrough.AddMesh(positions, normals, uvs, m.indices, m.material);
            }
            world_.geometry.AddMesh(std::move(positions), std::move(normals), std::move(uvs),
                                    m.indices, m.material);
        }
        return Status::Ok();
    }

    Status AddCones(const std::vector<Cone>& cones) {
        for (size_t i = 0; i < cones.size(); ++i) {
            const Cone& c = cones[i];
            const Vec3 base = ToRender(c.base, origin_), apex = ToRender(c.apex, origin_);
            RAYFARM_RETURN_IF_ERROR(CheckFinite(Finite(base) && Finite(apex), Nth("cone", i)));
            world_.geometry.AddCone(base, float(c.baseRadius), apex, float(c.apexRadius),
                                    c.material);
            if (SeeThrough(c.material)) {
                world_.seeThrough.AddCone(base, float(c.baseRadius), apex, float(c.apexRadius),
                                          c.material);
            }
        }
        return Status::Ok();
    }

private:
    bool SeeThrough(uint32_t material) {
        const bool yes = material < seeThroughByMaterial_.size() && seeThroughByMaterial_[material];
        anySeeThrough_ = anySeeThrough_ || yes;
        return yes;
    }

    World& world_;
    const Vec3d origin_;
    const std::vector<bool>& seeThroughByMaterial_;
    bool anySeeThrough_ = false;
};

}  // namespace

Expected<World> BuildWorld(const Scene& scene, FileSource& files) {
    World world;
    const Vec3d origin = scene.camera.eye;
    world.renderFromWorldOffset = origin;
    world.camera = ToRender(scene.camera, origin);
    world.background = Color(scene.background);
    world.ambient = Color(scene.ambient);
    RAYFARM_RETURN_IF_ERROR(AddMaterials(scene, files, world));
    std::vector<bool> seeThroughByMaterial;
    for (const MaterialData& d : world.materials) seeThroughByMaterial.push_back(d.transmits());
    RAYFARM_RETURN_IF_ERROR(AddLights(scene, origin, world));

    ShapeAdder shapes(world, origin, seeThroughByMaterial);
    RAYFARM_RETURN_IF_ERROR(shapes.AddSpheres(scene.spheres));
    RAYFARM_RETURN_IF_ERROR(shapes.AddPlanes(scene.planes));
    RAYFARM_RETURN_IF_ERROR(shapes.AddMeshes(scene.meshes));
    RAYFARM_RETURN_IF_ERROR(shapes.AddCones(scene.cones));
    world.geometry.MarkSeeThrough(std::move(seeThroughByMaterial));
    world.geometry.Build();
    if (shapes.anySeeThrough()) world.seeThrough.Build();
    return world;
}

}  // namespace rayfarm::scene
