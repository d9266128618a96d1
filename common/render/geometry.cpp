#include "common/render/geometry.h"

#include <utility>

#include "common/render/geometry_layout.h"
#include "common/util/check.h"

// A Geometry's construction and statistics. It is built in geometry_build.cpp and queried in
// geometry_nearest.cpp (nearest hit), geometry_shadow.cpp (shadow rays) and
// geometry_crossings.cpp (every crossing of a shadow ray through spheres).

namespace rayfarm::render {

Geometry::Geometry() : impl_(std::make_unique<Impl>()) {}
Geometry::~Geometry() = default;
Geometry::Geometry(Geometry&&) noexcept = default;
Geometry& Geometry::operator=(Geometry&&) noexcept = default;

void Geometry::AddSphere(const Vec3& center, float radius, uint32_t material) {
    RAYFARM_CHECK(!impl_->built);
    impl_->spheres.push_back({center, radius});
    impl_->sphereMaterials.push_back(material);
}

void Geometry::AddPlane(const Vec3& point, const Vec3& normal, const Vec3& uAxis, const Vec3& vAxis,
                        uint32_t material) {
    RAYFARM_CHECK(!impl_->built);
    impl_->planes.push_back({point, normal, uAxis, vAxis});
    impl_->planeMaterials.push_back(material);
}

void Geometry::AddMesh(std::vector<Vec3> positions, std::vector<Vec3> normals,
                       std::vector<Vec2> uvs, std::vector<uint32_t> indices, uint32_t material) {
    Impl& g = *impl_;
    RAYFARM_CHECK(!g.built);
    RAYFARM_CHECK(indices.size() % 3 == 0);
    RAYFARM_CHECK(normals.empty() || normals.size() == positions.size());
    RAYFARM_CHECK(uvs.empty() || uvs.size() == positions.size());
    for (const uint32_t index : indices) RAYFARM_CHECK(index < positions.size());
    const size_t triangles = indices.size() / 3;
    RAYFARM_CHECK(g.TotalBounded() + triangles <= kIndexMask);
    Impl::Mesh mesh;
    mesh.positions = std::move(positions);
    mesh.normals = std::move(normals);
    mesh.uvs = std::move(uvs);
    mesh.indices = std::move(indices);
    mesh.material = material;
    mesh.firstTriangle = g.triangleCount;
    g.triangleCount += uint32_t(triangles);
    g.meshes.push_back(std::move(mesh));
}

void Geometry::AddCone(const Vec3& base, float baseRadius, const Vec3& apex, float apexRadius,
                       uint32_t material) {
    RAYFARM_CHECK(!impl_->built);
    impl_->cones.push_back(MakeCone(base, baseRadius, apex, apexRadius));
    impl_->coneMaterials.push_back(material);
}

void Geometry::MarkSeeThrough(std::vector<bool> seeThroughByMaterial) {
    RAYFARM_CHECK(!impl_->built);
    impl_->seeThrough = std::move(seeThroughByMaterial);
}

Geometry::ShapeName Geometry::ShapeOf(uint32_t primitive) const {
    const Impl& g = *impl_;
    // The ids run over the spheres, then every mesh's triangles, then the cones, then planes.
    uint32_t id = primitive;
    if (id < g.spheres.size()) return {ShapeKind::kSphere, id, 0};
    id -= uint32_t(g.spheres.size());
    if (id < g.triangleCount) {
        uint32_t mesh = 0;
        while (mesh + 1 < g.meshes.size() && g.meshes[mesh + 1].firstTriangle <= id) ++mesh;
        return {ShapeKind::kTriangle, id - g.meshes[mesh].firstTriangle, mesh};
    }
    id -= g.triangleCount;
    if (id < g.cones.size()) return {ShapeKind::kCone, id, 0};
    id -= uint32_t(g.cones.size());
    return {ShapeKind::kPlane, id, 0};
}

Bounds3 Geometry::BoundedExtent() const { return impl_->bvh.RootBounds(); }

GeometryStats Geometry::Stats() const {
    const Impl& g = *impl_;
    GeometryStats stats;
    stats.primitives = g.boundedInBvh;
    stats.planes = g.planes.size();
    stats.bvhNodes = g.bvh.WideNodes().size();
    // The records and blocks hold both the leaf order (their ids) and the primitive data the
    // traversal reads; the meshes' own arrays, read only for a final hit's shading, are not
    // counted.
    stats.bvhBytes = g.bvh.WideNodes().size() * sizeof(WideBvhNode) +
                     g.records.size() * sizeof(PrimitiveRecord) +
                     g.blocks.size() * sizeof(TriangleBlock) +
                     g.sphereBlocks.size() * sizeof(SphereBlock) + g.blockOpaque.size() +
                     g.sphereBlockOpaque.size() + g.recordOpaque.size();
    stats.buildSeconds = g.buildSeconds;
    stats.traversalSimd = TraversalSimdName(g.bvh.Simd());
    return stats;
}

}  // namespace rayfarm::render
