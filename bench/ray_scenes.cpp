#include "bench/ray_scenes.h"

#include <tiny_obj_loader.h>

#include <array>
#include <cmath>
#include <unordered_map>
#include <utility>

#include "common/geometry/bounds.h"
#include "common/geometry/constants.h"
#include "common/geometry/frame.h"
#include "common/render/decision.h"
#include "common/render/ray_offset.h"
#include "common/util/rng.h"

namespace rayfarm::bench {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Places the camera on +z of a sphere around the scene (and a little above it), far enough for
// the sphere to fill `fill` of the vertical field of view, and the light up and to the right
// at twice the radius.
void FrameScene(BenchScene& scene, const Vec3& center, float radius, float fill) {
    const float halfFov = 0.5f * scene.verticalFovDegrees * float(kPi / 180.0);
    const float distance = radius / (std::tan(halfFov) * fill);
    scene.lookAt = center;
    scene.eye = center + distance * glm::normalize(Vec3(0.15f, 0.25f, 1.0f));
    scene.lightCenter = center + radius * Vec3(1.2f, 1.6f, 1.0f);
    scene.lightRadius = 0.25f * radius;
}

}  // namespace

void BenchScene::AddTo(render::Geometry& geometry) const {
    if (!indices.empty()) geometry.AddMesh(positions, {}, {}, indices, 0);
    for (size_t i = 0; i < centers.size(); ++i) geometry.AddSphere(centers[i], radii[i], 0);
}

Expected<BenchScene> LoadBunny(const std::string& path) {
    tinyobj::ObjReader reader;
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    if (!reader.ParseFromFile(path, config)) {
        return Status::Error(path + ": " + reader.Error());
    }
    BenchScene scene;
    scene.name = "bunny";
    const auto& vertices = reader.GetAttrib().vertices;
    for (size_t i = 0; i + 2 < vertices.size(); i += 3) {
        scene.positions.emplace_back(vertices[i], vertices[i + 1], vertices[i + 2]);
    }
    for (const tinyobj::shape_t& shape : reader.GetShapes()) {
        for (const tinyobj::index_t& index : shape.mesh.indices) {
            scene.indices.push_back(uint32_t(index.vertex_index));
        }
    }
    if (scene.indices.empty()) return Status::Error(path + ": no triangles");
    Bounds3 bounds;
    for (const Vec3& p : scene.positions) bounds.Extend(p);
    // The box's circumsphere is loose around the bunny; 1.3 makes it fill about half the image.
    FrameScene(scene, bounds.Centroid(), 0.5f * glm::length(bounds.Diagonal()), 1.3f);
    return scene;
}

BenchScene DisplacedIcosphere(int levels) {
    // The icosahedron's 12 vertices are the cyclic permutations of (0, +-1, +-phi).
    const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<Vec3d> points = {{-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0},
                                 {0, -1, phi}, {0, 1, phi}, {0, -1, -phi}, {0, 1, -phi},
                                 {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1}};
    for (Vec3d& p : points) p = glm::normalize(p);
    std::vector<uint32_t> faces = {0, 11, 5, 0, 5,  1,  0,  1,  7,  0,  7, 10, 0, 10, 11,
                                   1, 5,  9, 5, 11, 4,  11, 10, 2,  10, 7, 6,  7, 1,  8,
                                   3, 9,  4, 3, 4,  2,  3,  2,  6,  3,  6, 8,  3, 8,  9,
                                   4, 9,  5, 2, 4,  11, 6,  2,  10, 8,  6, 7,  9, 8,  1};
    for (int level = 0; level < levels; ++level) {
        std::unordered_map<uint64_t, uint32_t> midpoints;
        midpoints.reserve(faces.size() * 3 / 2);
        const auto midpoint = [&](uint32_t a, uint32_t b) {
            const uint64_t key = uint64_t(std::min(a, b)) << 32 | std::max(a, b);
            const auto [it, inserted] = midpoints.try_emplace(key, uint32_t(points.size()));
            if (inserted) points.push_back(glm::normalize(points[a] + points[b]));
            return it->second;
        };
        std::vector<uint32_t> next;
        next.reserve(faces.size() * 4);
        for (size_t f = 0; f < faces.size(); f += 3) {
            const uint32_t a = faces[f], b = faces[f + 1], c = faces[f + 2];
            const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            for (const uint32_t v : {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca}) {
                next.push_back(v);
            }
        }
        faces = std::move(next);
    }
    BenchScene scene;
    scene.name = "icosphere";
    scene.positions.reserve(points.size());
    float radius = 0;
    for (const Vec3d& p : points) {
        // Several octaves, so that the surface is rough at every level of the tree.
        const double displacement =
            0.08 * std::sin(5 * p.x) * std::sin(6 * p.y) * std::sin(7 * p.z) +
            0.03 * std::sin(23 * p.x + 17 * p.y) + 0.01 * std::sin(97 * p.z - 61 * p.x);
        const Vec3 q = Vec3((1.0 + displacement) * p);
        scene.positions.push_back(q);
        radius = std::max(radius, glm::length(q));
    }
    scene.indices = std::move(faces);
    FrameScene(scene, Vec3(0), radius, 0.9f);
    return scene;
}

BenchScene RandomSpheres(uint32_t count) {
    BenchScene scene;
    scene.name = "spheres";
    scene.centers.reserve(count);
    scene.radii.reserve(count);
    for (uint32_t i = 0; i < count; ++i) {
        const uint64_t h0 = util::Mix64(0x5e1ec7ed00000000ULL + 2 * uint64_t(i));
        const uint64_t h1 = util::Mix64(0x5e1ec7ed00000000ULL + 2 * uint64_t(i) + 1);
        const util::Uniform2 xy = util::ToUniform2(h0);
        const util::Uniform2 zr = util::ToUniform2(h1);
        scene.centers.emplace_back(2 * xy.u - 1, 2 * xy.v - 1, 2 * zr.u - 1);
        scene.radii.push_back(0.004f + 0.008f * zr.v);
    }
    // The cube's circumsphere (radius sqrt 3) filling 1.4 of the view: the cube fills the image.
    FrameScene(scene, Vec3(0), 1.7535f, 1.4f);
    return scene;
}

namespace {

// NxN jittered camera rays per pixel, in scanline order, a pixel's samples together.
std::vector<Ray> PrimaryRays(const BenchScene& scene, const RaySetOptions& options) {
    const Vec3 forward = glm::normalize(scene.lookAt - scene.eye);
    const Vec3 right = glm::normalize(glm::cross(forward, scene.up));
    const Vec3 up = glm::cross(right, forward);
    const float tanHalf = std::tan(0.5f * scene.verticalFovDegrees * float(kPi / 180.0));
    const float aspect = float(options.width) / float(options.height);
    const int n = options.samplesPerSide;

    std::vector<Ray> primary;
    primary.reserve(size_t(options.width) * options.height * n * n);
    for (int y = 0; y < options.height; ++y) {
        for (int x = 0; x < options.width; ++x) {
            for (int s = 0; s < n * n; ++s) {
                const util::SampleKey key{options.seed, uint32_t(x), uint32_t(y), uint32_t(s)};
                const util::Uniform2 jitter = util::ToUniform2(
                    util::HashKey(key, uint64_t(render::Decision::kBenchPixelJitter), 0));
                const int column = s % n;
                const int row = s / n;
                const float px = float(x) + (float(column) + jitter.u) / float(n);
                const float py = float(y) + (float(row) + jitter.v) / float(n);
                const float sx = (2 * px / float(options.width) - 1) * tanHalf * aspect;
                const float sy = (1 - 2 * py / float(options.height)) * tanHalf;
                primary.push_back(
                    {scene.eye, glm::normalize(forward + sx * right + sy * up), kInfinity});
            }
        }
    }
    return primary;
}

}  // namespace

RaySets MakeRaySets(const BenchScene& scene, const render::Geometry& geometry,
                    const RaySetOptions& options) {
    const int n = options.samplesPerSide;
    RaySets sets;
    sets.primary = PrimaryRays(scene, options);
    for (size_t i = 0; i < sets.primary.size(); ++i) {
        const Ray& ray = sets.primary[i];
        render::SurfaceHit hit;
        if (!geometry.Intersect(ray, hit)) continue;
        const Vec3 n0 = glm::dot(hit.geometricNormal, ray.direction) < 0 ? hit.geometricNormal
                                                                         : -hit.geometricNormal;
        // The pixel and sample are recovered from the ray index; the decisions are the
        // benchmark's own (any fixed ids would do: they only need to be independent).
        const uint32_t samples = uint32_t(n * n);
        const util::SampleKey key{options.seed, uint32_t(i / samples % options.width),
                                  uint32_t(i / samples / options.width), uint32_t(i % samples)};
        const util::Uniform2 u =
            util::ToUniform2(util::HashKey(key, uint64_t(render::Decision::kBenchDiffuse), 0));
        // Cosine-distributed: a uniform point on the unit disk lifted to the hemisphere
        // (Malley's method).
        const float r = std::sqrt(u.u);
        const float angle = kTwoPi * u.v;
        const Vec3 local(r * std::cos(angle), r * std::sin(angle),
                         std::sqrt(std::max(0.0f, 1 - u.u)));
        const Vec3 diffuse = glm::normalize(Frame::FromAxis(n0).ToWorld(local));
        sets.diffuse.push_back(
            {render::OffsetRayOrigin(hit.position, n0, diffuse), diffuse, kInfinity});

        // A uniform point on the light sphere: z uniform in [-1, 1] (Archimedes).
        const util::Uniform2 l =
            util::ToUniform2(util::HashKey(key, uint64_t(render::Decision::kBenchLightPoint), 0));
        const float z = 1 - 2 * l.u;
        const float ring = std::sqrt(std::max(0.0f, 1 - z * z));
        const float lightAngle = kTwoPi * l.v;
        const Vec3 onLight(ring * std::cos(lightAngle), ring * std::sin(lightAngle), z);
        const Vec3 target = scene.lightCenter + scene.lightRadius * onLight;
        const Vec3 origin = render::OffsetRayOrigin(hit.position, n0, target - hit.position);
        const Vec3 toLight = target - origin;
        const float distance = glm::length(toLight);
        sets.shadow.push_back({origin, toLight / distance, distance});
    }
    return sets;
}

}  // namespace rayfarm::bench
