#include "common/render/geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <utility>

#include "common/render/bvh.h"
#include "common/render/cone.h"
#include "common/render/plane.h"
#include "common/render/sphere.h"
#include "common/render/sphere4.h"
#include "common/render/triangle.h"
#include "common/render/triangle4.h"
#include "common/util/check.h"
#include "common/util/huge_page_allocator.h"
#include "common/util/stopwatch.h"

namespace rayfarm::render {
namespace {

enum class Kind : uint32_t { kSphere = 0, kTriangle = 1, kCone = 2 };

constexpr uint32_t kKindShift = 30;
constexpr uint32_t kIndexMask = (1u << kKindShift) - 1;
constexpr uint32_t kNoRecord = 0xffffffffu;
// A leaf reference is the index of its first TriangleBlock, SphereBlock or PrimitiveRecord,
// told apart by these bits.
constexpr uint32_t kTriangleBlockFlag = 1u << 31;
constexpr uint32_t kSphereBlockFlag = 1u << 30;
constexpr uint32_t kReferenceMask = kSphereBlockFlag - 1;

uint32_t Tag(Kind kind, uint32_t index) { return uint32_t(kind) << kKindShift | index; }

// How a leaf's primitives are laid out for the intersectors.
enum class LeafLayout { kTriangleBlocks, kSphereBlocks, kRecords };

// One bounded primitive in BVH leaf order: its shape, copied out of its arrays so that a leaf's
// primitives sit together in memory, and which primitive it is. Nine floats hold a triangle's
// three vertices, a sphere (4) or a cone (9); 40 bytes in all.
struct PrimitiveRecord {
    float data[9];
    uint32_t tagged;  // kind << 30 | index among the primitives of that kind

    Kind GetKind() const { return Kind(tagged >> kKindShift); }
    uint32_t Index() const { return tagged & kIndexMask; }
    Vec3 At(int i) const { return Vec3(data[i], data[i + 1], data[i + 2]); }
    void Set(int i, const Vec3& v) {
        data[i] = v.x;
        data[i + 1] = v.y;
        data[i + 2] = v.z;
    }

    SphereShape Sphere() const { return {At(0), data[3]}; }
    ConeShape Cone() const {
        ConeShape s;
        s.base = At(0);
        s.length = data[3];
        s.axis = At(4);
        s.baseRadius = data[7];
        s.apexRadius = data[8];
        return s;
    }
};
static_assert(sizeof(PrimitiveRecord) == 40);

bool IsFinite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

bool IsFinite(const Bounds3& b) { return IsFinite(b.lower) && IsFinite(b.upper); }

// Boxes computed with rounding (c - r, a square root) may end half an ulp inside the surface;
// widen them by a few ulps of their largest coordinate so that the BVH never culls what the
// intersector would hit. Triangle boxes are exact (min/max of the vertices) and stay as they are.
Bounds3 Widen(Bounds3 b) {
    const Vec3 magnitude = glm::max(glm::abs(b.lower), glm::abs(b.upper));
    const float pad = std::max({magnitude.x, magnitude.y, magnitude.z}) * 0x1p-20f;
    b.lower -= Vec3(pad);
    b.upper += Vec3(pad);
    return b;
}

// Whether the vertices are not collinear, decided exactly: differences of floats and their
// products are exact in double, and a difference of two exact products is 0 only if they are
// equal. A collinear triangle is left out of the BVH, because the intersector's shear rounds
// and could give it a sliver of area that rays hit.
bool HasArea(const Vec3& p0, const Vec3& p1, const Vec3& p2) {
    const Vec3d e1 = Vec3d(p1) - Vec3d(p0);
    const Vec3d e2 = Vec3d(p2) - Vec3d(p0);
    return glm::cross(e1, e2) != Vec3d(0.0);
}

}  // namespace

struct Geometry::Impl {
    struct Mesh {
        std::vector<Vec3> positions;
        std::vector<Vec3> normals;
        std::vector<Vec2> uvs;
        std::vector<uint32_t> indices;
        uint32_t material = 0;
        uint32_t firstTriangle = 0;  // index of its first triangle among all triangles
    };

    std::vector<SphereShape> spheres;
    std::vector<uint32_t> sphereMaterials;
    std::vector<Mesh> meshes;
    uint32_t triangleCount = 0;
    std::vector<ConeShape> cones;
    std::vector<uint32_t> coneMaterials;
    std::vector<PlaneShape> planes;
    std::vector<uint32_t> planeMaterials;

    Bvh bvh;
    // Leaves of triangles only are TriangleBlocks and leaves of spheres only SphereBlocks,
    // tested four at a time; any other leaf keeps its primitives as records, in leaf order.
    util::LargeVector<TriangleBlock> blocks;
    util::LargeVector<SphereBlock> sphereBlocks;
    util::LargeVector<PrimitiveRecord> records;
    size_t boundedInBvh = 0;
    // Set by MarkSeeThrough. Only if some primitive is see-through, Build fills the masks of
    // opaque lanes (bit i for lane i) parallel to blocks, sphereBlocks and records.
    std::vector<bool> seeThrough;
    bool anySeeThrough = false;
    std::vector<uint8_t> blockOpaque, sphereBlockOpaque, recordOpaque;
    bool hasTriangles = false;  // in the tree
    bool hasSpheres = false;
    bool built = false;
    double buildSeconds = 0;

    // A default-constructed, never-built Geometry is an empty world; one with shapes that was
    // not built is a programming error. Returns "no hit".
    bool CheckUnbuiltIsEmpty() const {
        RAYFARM_CHECK(TotalBounded() == 0 && planes.empty());
        return false;
    }

    uint32_t TotalBounded() const {
        return uint32_t(spheres.size()) + triangleCount + uint32_t(cones.size());
    }

    const Mesh& MeshOf(uint32_t triangle) const {
        // The last mesh that starts at or before `triangle`. An empty mesh shares its start with
        // the next one, so it is never the last.
        auto it = std::upper_bound(meshes.begin(), meshes.end(), triangle,
                                   [](uint32_t t, const Mesh& m) { return t < m.firstTriangle; });
        return *(it - 1);
    }

    std::array<Vec3, 3> TriangleVertices(uint32_t triangle) const {
        const Mesh& mesh = MeshOf(triangle);
        const uint32_t* v = &mesh.indices[3 * size_t(triangle - mesh.firstTriangle)];
        return {mesh.positions[v[0]], mesh.positions[v[1]], mesh.positions[v[2]]};
    }
    PrimitiveRecord RecordOf(uint32_t tagged) const;

    struct Nearest;
    class NearestLeaf;
    void FindNearest(const Ray& ray, Nearest& out) const;
    void FindNearestPair(const Ray& a, Nearest& outA, const Ray& b, Nearest& outB) const;
    bool SurfaceOf(const Ray& ray, const Nearest& found, SurfaceHit& hit, HitUv uv) const;
    uint32_t PrimitiveId(const Nearest& nearest) const;

    void FillTriangleHit(uint32_t triangle, const TriangleHit& th, const Ray& ray,
                         SurfaceHit& hit) const;

    bool SeeThrough(uint32_t material) const {
        return material < seeThrough.size() && seeThrough[material];
    }
    uint32_t MaterialOf(Kind kind, uint32_t index) const {
        switch (kind) {
            case Kind::kSphere:
                return sphereMaterials[index];
            case Kind::kTriangle:
                return MeshOf(index).material;
            case Kind::kCone:
                break;
        }
        return coneMaterials[index];
    }
    void FillOpaqueMasks();
    template <bool kOpaqueOnly>
    Shadow ShadowOf(const Ray& ray, uint32_t& occluder) const;

    static bool EntersOwnBox(const Ray& ray, const Bounds3& box);
    // Whether the bounded primitive `tagged` is hit with t in (0, ray.tMax) and the traversal
    // would reach it.
    bool HintOccludes(const Ray& ray, uint32_t tagged) const;
};

Geometry::Geometry() : impl_(std::make_unique<Impl>()) {}
Geometry::~Geometry() = default;
Geometry::Geometry(Geometry&&) noexcept = default;
Geometry& Geometry::operator=(Geometry&&) noexcept = default;

void Geometry::AddSphere(const Vec3& center, float radius, uint32_t material) {
    RAYFARM_CHECK(!impl_->built);
    impl_->spheres.push_back({center, radius});
    impl_->sphereMaterials.push_back(material);
}

void Geometry::AddPlane(const Vec3& point, const Vec3& normal, const Vec3& uAxis,
                        const Vec3& vAxis, uint32_t material) {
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

void Geometry::Impl::FillOpaqueMasks() {
    const auto opaque = [&](Kind kind, uint32_t index) {
        return !SeeThrough(MaterialOf(kind, index));
    };
    bool any = false;
    for (uint32_t i = 0; i < planes.size(); ++i) any = any || SeeThrough(planeMaterials[i]);
    for (uint32_t i = 0; i < spheres.size(); ++i) any = any || !opaque(Kind::kSphere, i);
    for (const Mesh& mesh : meshes) any = any || SeeThrough(mesh.material);
    for (uint32_t i = 0; i < cones.size(); ++i) any = any || !opaque(Kind::kCone, i);
    anySeeThrough = any;
    if (!any) return;
    // Padding lanes name primitive 0; the lane count keeps them out of every test.
    for (const TriangleBlock& block : blocks) {
        uint8_t bits = 0;
        for (int lane = 0; lane < 4; ++lane) {
            if (opaque(Kind::kTriangle, block.triangle[lane])) bits |= uint8_t(1u << lane);
        }
        blockOpaque.push_back(bits);
    }
    for (const SphereBlock& block : sphereBlocks) {
        uint8_t bits = 0;
        for (int lane = 0; lane < 4; ++lane) {
            if (opaque(Kind::kSphere, block.sphere[lane])) bits |= uint8_t(1u << lane);
        }
        sphereBlockOpaque.push_back(bits);
    }
    for (const PrimitiveRecord& r : records) recordOpaque.push_back(opaque(r.GetKind(), r.Index()));
}

void Geometry::Build() {
    Impl& g = *impl_;
    RAYFARM_CHECK(!g.built);
    RAYFARM_CHECK(g.TotalBounded() <= kIndexMask);
    util::Stopwatch stopwatch;

    // Primitives that can never be hit (no area, non-finite) stay out of the tree, so that
    // every box is finite; their ids stay reserved.
    util::LargeVector<Bounds3> bounds;
    util::LargeVector<uint32_t> tags;
    bounds.reserve(g.TotalBounded());
    tags.reserve(g.TotalBounded());
    const auto add = [&](const Bounds3& b, Kind kind, uint32_t index) {
        if (!IsFinite(b) || b.Empty()) return;
        g.hasTriangles = g.hasTriangles || kind == Kind::kTriangle;
        g.hasSpheres = g.hasSpheres || kind == Kind::kSphere;
        bounds.push_back(b);
        tags.push_back(Tag(kind, index));
    };
    for (uint32_t i = 0; i < g.spheres.size(); ++i) {
        if (g.spheres[i].radius > 0.0f) add(Widen(SphereBounds(g.spheres[i])), Kind::kSphere, i);
    }
    for (const Impl::Mesh& mesh : g.meshes) {
        const uint32_t count = uint32_t(mesh.indices.size() / 3);
        for (uint32_t i = 0; i < count; ++i) {
            const uint32_t* v = &mesh.indices[3 * size_t(i)];
            const Vec3& p0 = mesh.positions[v[0]];
            const Vec3& p1 = mesh.positions[v[1]];
            const Vec3& p2 = mesh.positions[v[2]];
            if (!HasArea(p0, p1, p2)) continue;
            add(TriangleBounds(p0, p1, p2), Kind::kTriangle, mesh.firstTriangle + i);
        }
    }
    for (uint32_t i = 0; i < g.cones.size(); ++i) {
        if (g.cones[i].length > 0.0f) add(Widen(ConeBounds(g.cones[i])), Kind::kCone, i);
    }

    BvhBuildOptions bvhOptions;
    bvhOptions.traversalCost = 3.0f;
    bvhOptions.maxLeafPrimitives = 8;
    const std::vector<uint32_t> order = g.bvh.Build(bounds, bvhOptions);
    g.bvh.ReleaseBinaryNodes();  // the traversal reads only the wide tree
    bounds = {};

    // Each leaf becomes triangle blocks, sphere blocks or records, read straight from the
    // shapes' arrays. The arrays are counted first and allocated once at their size. Before,
    // every primitive was first copied in leaf order, and the blocks were grown by doubling,
    // then shrunk: copied about twice, their fresh pages faulted in each time. That made the
    // layout cost three quarters as much as building the tree (1.3M triangles; bench/NOTES.md,
    // change 30).
    const auto kindAt = [&](uint32_t i) { return Kind(tags[order[i]] >> kKindShift); };
    const auto layoutOf = [&](uint32_t first, uint32_t count) {
        const Kind kind = kindAt(first);
        for (uint32_t i = first + 1; i < first + count; ++i) {
            if (kindAt(i) != kind) return LeafLayout::kRecords;
        }
        return kind == Kind::kTriangle ? LeafLayout::kTriangleBlocks
               : kind == Kind::kSphere ? LeafLayout::kSphereBlocks
                                       : LeafLayout::kRecords;
    };
    size_t triangleBlocks = 0, sphereBlocks = 0, records = 0;
    g.bvh.ForEachLeaf([&](uint32_t first, uint32_t count) {
        const size_t blocksOfFour = (count + 3) / 4;
        switch (layoutOf(first, count)) {
            case LeafLayout::kTriangleBlocks:
                triangleBlocks += blocksOfFour;
                break;
            case LeafLayout::kSphereBlocks:
                sphereBlocks += blocksOfFour;
                break;
            case LeafLayout::kRecords:
                records += count;
                break;
        }
    });
    g.blocks.reserve(triangleBlocks);
    g.sphereBlocks.reserve(sphereBlocks);
    g.records.reserve(records);

    // Lay each leaf out for its intersector and point the tree at it. A block holds four
    // primitives; fillLane puts one (its index among its kind) into a lane.
    const auto fillBlocks = [&](auto& blocks, uint32_t flag, uint32_t first, uint32_t count,
                                const auto& fillLane) {
        const uint32_t reference = uint32_t(blocks.size()) | flag;
        for (uint32_t j = 0; j < count; j += 4) {
            auto& block = blocks.emplace_back();  // value-initialised: empty lanes are zero
            for (uint32_t lane = 0; lane < 4 && j + lane < count; ++lane) {
                fillLane(block, lane, tags[order[first + j + lane]] & kIndexMask);
            }
        }
        return reference;
    };
    g.bvh.RemapLeaves([&](uint32_t first, uint32_t count) -> uint32_t {
        switch (layoutOf(first, count)) {
            case LeafLayout::kTriangleBlocks:
                return fillBlocks(g.blocks, kTriangleBlockFlag, first, count,
                                  [&](TriangleBlock& block, uint32_t lane, uint32_t triangle) {
                                      const std::array<Vec3, 3> p = g.TriangleVertices(triangle);
                                      for (int vertex = 0; vertex < 3; ++vertex) {
                                          for (int axis = 0; axis < 3; ++axis) {
                                              block.p[vertex][axis][lane] = p[vertex][axis];
                                          }
                                      }
                                      block.triangle[lane] = triangle;
                                  });
            case LeafLayout::kSphereBlocks:
                return fillBlocks(g.sphereBlocks, kSphereBlockFlag, first, count,
                                  [&](SphereBlock& block, uint32_t lane, uint32_t sphere) {
                                      const SphereShape& shape = g.spheres[sphere];
                                      for (int axis = 0; axis < 3; ++axis) {
                                          block.center[axis][lane] = shape.center[axis];
                                      }
                                      block.radius[lane] = shape.radius;
                                      block.sphere[lane] = sphere;
                                  });
            case LeafLayout::kRecords:
                break;
        }
        const uint32_t reference = uint32_t(g.records.size());
        for (uint32_t i = first; i < first + count; ++i) {
            g.records.push_back(g.RecordOf(tags[order[i]]));
        }
        return reference;
    });
    RAYFARM_CHECK(g.blocks.size() == triangleBlocks && g.sphereBlocks.size() == sphereBlocks &&
                  g.records.size() == records);
    RAYFARM_CHECK(g.blocks.size() <= kReferenceMask && g.sphereBlocks.size() <= kReferenceMask &&
                  g.records.size() <= kReferenceMask);
    g.FillOpaqueMasks();
    g.boundedInBvh = order.size();
    g.built = true;
    g.buildSeconds = stopwatch.Seconds();
}

// A bounded primitive's shape copied into a record, with the same floats as its own array.
PrimitiveRecord Geometry::Impl::RecordOf(uint32_t tagged) const {
    PrimitiveRecord r{};
    r.tagged = tagged;
    const uint32_t index = r.Index();
    switch (r.GetKind()) {
        case Kind::kSphere:
            r.Set(0, spheres[index].center);
            r.data[3] = spheres[index].radius;
            break;
        case Kind::kTriangle: {
            const std::array<Vec3, 3> p = TriangleVertices(index);
            for (int k = 0; k < 3; ++k) r.Set(3 * k, p[k]);
            break;
        }
        case Kind::kCone: {
            const ConeShape& s = cones[index];
            r.Set(0, s.base);
            r.data[3] = s.length;
            r.Set(4, s.axis);
            r.data[7] = s.baseRadius;
            r.data[8] = s.apexRadius;
            break;
        }
    }
    return r;
}

void Geometry::Impl::FillTriangleHit(uint32_t triangle, const TriangleHit& th, const Ray& ray,
                                     SurfaceHit& hit) const {
    const Mesh& mesh = MeshOf(triangle);
    const uint32_t* v = &mesh.indices[3 * size_t(triangle - mesh.firstTriangle)];
    // The same floats the intersector saw (its copies were made from these).
    const Vec3 p0 = mesh.positions[v[0]], p1 = mesh.positions[v[1]], p2 = mesh.positions[v[2]];
    // The barycentric point is more accurate than o + t d: its error does not grow with t.
    hit.position = th.b0 * p0 + th.b1 * p1 + th.b2 * p2;
    Vec3 ng = glm::cross(p1 - p0, p2 - p0);
    const float ngLength = glm::length(ng);
    // A sliver can hit yet have a cross product that underflows; face the ray then.
    ng = ngLength > 0.0f && std::isfinite(ngLength) ? ng / ngLength : -ray.direction;
    hit.geometricNormal = ng;
    hit.shadingNormal = ng;
    if (!mesh.normals.empty()) {
        const Vec3 n = th.b0 * mesh.normals[v[0]] + th.b1 * mesh.normals[v[1]] +
                       th.b2 * mesh.normals[v[2]];
        const float length = glm::length(n);
        if (length > 0.0f && std::isfinite(length)) {
            const Vec3 unit = n / length;
            hit.shadingNormal = glm::dot(unit, ng) < 0.0f ? -unit : unit;
        }
    }
    hit.uv = mesh.uvs.empty() ? Vec2(th.b1, th.b2)
                              : th.b0 * mesh.uvs[v[0]] + th.b1 * mesh.uvs[v[1]] +
                                    th.b2 * mesh.uvs[v[2]];
    hit.material = mesh.material;
    hit.primitive = uint32_t(spheres.size()) + triangle;
}

// The nearest bounded primitive (kind and index) and plane a ray hits, with its t; the
// part of a nearest-hit query before any shading work.
struct Geometry::Impl::Nearest {
    float t = kInfinity;
    uint32_t tagged = kNoRecord;  // the bounded primitive: Tag(kind, index)
    uint32_t plane = kNoRecord;   // when set, it is nearer than `tagged`
    TriangleHit triangle;         // of `tagged`, if that is a triangle
};

// One ray's nearest-hit query over the tree's leaves: Bvh::Traverse's leaf function, with the
// intersectors' per-ray values and the nearest bounded primitive found so far.
class Geometry::Impl::NearestLeaf {
public:
    NearestLeaf(const Impl& g, const Ray& ray) : g_(g), ray_(ray) {
        // Each intersector's per-ray values, only if the tree holds its kind (three divisions
        // each): a scene pays for the shapes it has. The triangle test's shear is made at the
        // first leaf with triangles: many rays (towards the sky, through a fractal's holes)
        // meet none.
        if (g.hasSpheres) sphereRay_ = SphereRay4(ray);
    }

    bool operator()(uint32_t first, uint32_t count, float& t) {
        if (first & kTriangleBlockFlag) {
            MakeTriangleRay();
            const TriangleBlock* block = g_.blocks.data() + (first & kReferenceMask);
            for (uint32_t j = 0; j < count; j += 4, ++block) {
                const int lanes = int(std::min(count - j, 4u));
                const int lane = IntersectTriangleBlock(triangleRay_, *block, lanes, t, triangle_);
                if (lane >= 0) nearest_ = Tag(Kind::kTriangle, block->triangle[lane]);
            }
            return false;
        }
        if (first & kSphereBlockFlag) {
            const SphereBlock* block = g_.sphereBlocks.data() + (first & kReferenceMask);
            for (uint32_t j = 0; j < count; j += 4, ++block) {
                const int lanes = int(std::min(count - j, 4u));
                const int lane = IntersectSphereBlock(sphereRay_, *block, lanes, t);
                if (lane >= 0) nearest_ = Tag(Kind::kSphere, block->sphere[lane]);
            }
            return false;
        }
        for (uint32_t i = first; i < first + count; ++i) {
            const PrimitiveRecord& r = g_.records[i];
            float tHit;
            switch (r.GetKind()) {
                case Kind::kSphere:
                    if (IntersectSphere(r.Sphere(), ray_.origin, ray_.direction, t, tHit)) {
                        t = tHit;
                        nearest_ = r.tagged;
                    }
                    break;
                case Kind::kTriangle:
                    MakeTriangleRay();
                    if (IntersectTriangle(triangleRay_.ray, r.At(0), r.At(3), r.At(6), t,
                                          triangle_)) {
                        t = triangle_.t;
                        nearest_ = r.tagged;
                    }
                    break;
                case Kind::kCone:
                    if (IntersectCone(r.Cone(), ray_.origin, ray_.direction, t, tHit)) {
                        t = tHit;
                        nearest_ = r.tagged;
                    }
                    break;
            }
        }
        return false;
    }

    // The result, with the planes tested against the bounded primitives' nearest t.
    void Finish(float tMax, Nearest& out) const {
        uint32_t nearestPlane = kNoRecord;
        for (uint32_t i = 0; i < g_.planes.size(); ++i) {
            float tHit;
            if (IntersectPlane(g_.planes[i], ray_.origin, ray_.direction, tMax, tHit)) {
                tMax = tHit;
                nearestPlane = i;
            }
        }
        out.t = tMax;
        out.tagged = nearest_;
        out.plane = nearestPlane;
        // triangle_ is only written on a hit, so it belongs to `nearest_` if that is a triangle.
        out.triangle = triangle_;
    }

private:
    void MakeTriangleRay() {
        if (!triangleRayMade_) triangleRay_ = TriangleRay4(ray_);
        triangleRayMade_ = true;
    }

    const Impl& g_;
    const Ray& ray_;
    TriangleRay4 triangleRay_;
    bool triangleRayMade_ = false;
    SphereRay4 sphereRay_;
    uint32_t nearest_ = kNoRecord;
    TriangleHit triangle_;
};

void Geometry::Impl::FindNearest(const Ray& ray, Nearest& out) const {
    NearestLeaf leaf(*this, ray);
    float tMax = ray.tMax;
    bvh.Traverse(ray, tMax, leaf);
    leaf.Finish(tMax, out);
}

void Geometry::Impl::FindNearestPair(const Ray& a, Nearest& outA, const Ray& b,
                                     Nearest& outB) const {
    NearestLeaf leafA(*this, a), leafB(*this, b);
    float tMaxA = a.tMax, tMaxB = b.tMax;
    bvh.TraversePair(a, tMaxA, leafA, b, tMaxB, leafB);
    leafA.Finish(tMaxA, outA);
    leafB.Finish(tMaxB, outB);
}

uint32_t Geometry::Impl::PrimitiveId(const Nearest& n) const {
    if (n.plane != kNoRecord) return TotalBounded() + n.plane;
    const uint32_t index = n.tagged & kIndexMask;
    switch (Kind(n.tagged >> kKindShift)) {
        case Kind::kSphere:
            return index;
        case Kind::kTriangle:
            return uint32_t(spheres.size()) + index;
        case Kind::kCone:
            break;
    }
    return uint32_t(spheres.size()) + triangleCount + index;
}

bool Geometry::IntersectPrimitive(const Ray& ray, float& t, uint32_t& primitive) const {
    const Impl& g = *impl_;
    if (!g.built) return g.CheckUnbuiltIsEmpty();
    Impl::Nearest nearest;
    g.FindNearest(ray, nearest);
    if (nearest.plane == kNoRecord && nearest.tagged == kNoRecord) return false;
    t = nearest.t;
    primitive = g.PrimitiveId(nearest);
    return true;
}

bool Geometry::Intersect(const Ray& ray, SurfaceHit& hit, HitUv uv) const {
    const Impl& g = *impl_;
    if (!g.built) return g.CheckUnbuiltIsEmpty();
    Impl::Nearest found;
    g.FindNearest(ray, found);
    return g.SurfaceOf(ray, found, hit, uv);
}

void Geometry::IntersectPair(const Ray& a, SurfaceHit& hitA, bool& anyA, const Ray& b,
                             SurfaceHit& hitB, bool& anyB, HitUv uv) const {
    const Impl& g = *impl_;
    if (!g.built) {
        anyA = anyB = g.CheckUnbuiltIsEmpty();
        return;
    }
    Impl::Nearest foundA, foundB;
    g.FindNearestPair(a, foundA, b, foundB);
    anyA = g.SurfaceOf(a, foundA, hitA, uv);
    anyB = g.SurfaceOf(b, foundB, hitB, uv);
}

// The surface of the hit FindNearest found, or false if it found none.
bool Geometry::Impl::SurfaceOf(const Ray& ray, const Nearest& found, SurfaceHit& hit,
                               HitUv uv) const {
    const float tMax = found.t;
    const uint32_t nearest = found.tagged;
    const uint32_t nearestPlane = found.plane;
    const TriangleHit& nearestTriangle = found.triangle;

    if (nearestPlane != kNoRecord) {
        const PlaneShape& plane = planes[nearestPlane];
        const PlaneSurface surface = PlaneSurfaceAt(plane, ray.At(tMax));
        hit.t = tMax;
        hit.position = surface.position;
        hit.geometricNormal = plane.normal;
        hit.shadingNormal = plane.normal;
        hit.uv = surface.uv;
        hit.material = planeMaterials[nearestPlane];
        hit.primitive = TotalBounded() + nearestPlane;
        return true;
    }
    if (nearest == kNoRecord) return false;

    const uint32_t index = nearest & kIndexMask;
    hit.t = tMax;
    // The shapes' own arrays hold the same floats as the copies the intersectors read.
    switch (Kind(nearest >> kKindShift)) {
        case Kind::kSphere: {
            const SphereSurface surface =
                SphereSurfaceAt(spheres[index], ray.At(tMax), uv == HitUv::kFill);
            hit.position = surface.position;
            hit.geometricNormal = surface.normal;
            hit.shadingNormal = surface.normal;
            hit.uv = surface.uv;
            hit.material = sphereMaterials[index];
            hit.primitive = index;
            break;
        }
        case Kind::kTriangle:
            FillTriangleHit(index, nearestTriangle, ray, hit);
            break;
        case Kind::kCone: {
            const ConeSurface surface =
                ConeSurfaceAt(cones[index], ray.At(tMax), uv == HitUv::kFill);
            hit.position = surface.position;
            hit.geometricNormal = surface.normal;
            hit.shadingNormal = surface.normal;
            hit.uv = surface.uv;
            hit.material = coneMaterials[index];
            hit.primitive = uint32_t(spheres.size()) + triangleCount + index;
            break;
        }
    }
    return true;
}

bool Geometry::SpheresOnly() const {
    const Impl& g = *impl_;
    return g.built && g.triangleCount == 0 && g.cones.empty() && g.planes.empty();
}

size_t Geometry::SphereCrossings(const Ray& ray, std::span<Crossing> out) const {
    const Impl& g = *impl_;
    RAYFARM_CHECK(SpheresOnly());
    const auto before = [](const Crossing& a, const Crossing& b) {
        return a.t < b.t || (a.t == b.t && a.primitive < b.primitive);
    };
    size_t found = 0;
    // Into the sorted prefix, by insertion: a shadow ray crosses a few surfaces at most.
    const auto insert = [&](const Crossing& crossing) {
        size_t i;
        if (found < out.size()) {
            i = found++;
        } else if (!out.empty() && before(crossing, out.back())) {
            i = out.size() - 1;  // the farthest kept one makes way
        } else {
            return;
        }
        for (; i > 0 && before(crossing, out[i - 1]); --i) out[i] = out[i - 1];
        out[i] = crossing;
    };
    // Every leaf the segment enters, in any order: the sort makes the order of the result.
    float tMax = ray.tMax;
    g.bvh.Traverse<true>(ray, tMax, [&](uint32_t first, uint32_t count, float&) {
        RAYFARM_CHECK(first & kSphereBlockFlag);  // a tree of spheres has sphere leaves only
        const SphereBlock* block = g.sphereBlocks.data() + (first & kReferenceMask);
        for (uint32_t j = 0; j < count; j += 4, ++block) {
            const int lanes = int(std::min(count - j, 4u));
            for (int lane = 0; lane < lanes; ++lane) {
                float t[2];
                const int roots =
                    SphereRoots(block->Shape(lane), ray.origin, ray.direction, ray.tMax, t);
                const uint32_t sphere = block->sphere[lane];
                for (int k = 0; k < roots; ++k) insert({t[k], sphere, g.sphereMaterials[sphere]});
            }
        }
        return false;
    });
    return found;
}

bool Geometry::Occluded(const Ray& ray) const {
    uint32_t occluder = kNoOccluder;
    return Occluded(ray, occluder);
}

// Whether the ray enters `box` with t in (0, tMax), by the traversal's arithmetic (bvh.h):
// (plane - o) * (1 / d), the far distance widened by kSlabFarScale, NaN distances dropped.
// Rounding is monotone, so a ray this says enters a primitive's own box enters every node
// box around it in the traversal too: the primitive's leaf would be visited.
bool Geometry::Impl::EntersOwnBox(const Ray& ray, const Bounds3& box) {
    BvhNode node;
    node.lower = box.lower;
    node.upper = box.upper;
    const Vec3 invDirection = 1.0f / ray.direction;
    const uint32_t negative = (invDirection.x < 0.0f ? 1u : 0u) |
                              (invDirection.y < 0.0f ? 2u : 0u) |
                              (invDirection.z < 0.0f ? 4u : 0u);
    return detail::EntersBox(node, ray.origin, invDirection, negative, ray.tMax);
}

bool Geometry::Impl::HintOccludes(const Ray& ray, uint32_t tagged) const {
    const uint32_t index = tagged & kIndexMask;
    float tHit;
    switch (Kind(tagged >> kKindShift)) {
        case Kind::kSphere: {
            const SphereShape& s = spheres[index];
            return EntersOwnBox(ray, Widen(SphereBounds(s))) &&
                   IntersectSphere(s, ray.origin, ray.direction, ray.tMax, tHit);
        }
        case Kind::kTriangle: {
            const Mesh& mesh = MeshOf(index);
            const uint32_t* v = &mesh.indices[3 * size_t(index - mesh.firstTriangle)];
            const Vec3& p0 = mesh.positions[v[0]];
            const Vec3& p1 = mesh.positions[v[1]];
            const Vec3& p2 = mesh.positions[v[2]];
            TriangleHit th;
            return EntersOwnBox(ray, TriangleBounds(p0, p1, p2)) &&
                   IntersectTriangle(TriangleRay(ray), p0, p1, p2, ray.tMax, th);
        }
        case Kind::kCone: {
            const ConeShape& s = cones[index];
            return EntersOwnBox(ray, Widen(ConeBounds(s))) &&
                   IntersectCone(s, ray.origin, ray.direction, ray.tMax, tHit);
        }
    }
    return false;
}

bool Geometry::Occluded(const Ray& ray, uint32_t& occluder) const {
    return ShadowOf(ray, occluder) == Shadow::kBlocked;
}

Geometry::Shadow Geometry::ShadowOf(const Ray& ray, uint32_t& occluder) const {
    const Impl& g = *impl_;
    if (!g.built) return g.CheckUnbuiltIsEmpty() ? Shadow::kBlocked : Shadow::kOpen;
    return g.anySeeThrough ? g.ShadowOf<true>(ray, occluder) : g.ShadowOf<false>(ray, occluder);
}

// An any-hit query over the opaque primitives. With kOpaqueOnly it also tests the see-through
// ones it meets, only to note that the ray may cross one: the traversal does not stop for
// them and keeps tMax, so it reaches every leaf the ray enters and misses none of them.
template <bool kOpaqueOnly>
Geometry::Shadow Geometry::Impl::ShadowOf(const Ray& ray, uint32_t& occluder) const {
    bool seeThroughMet = false;
    for (uint32_t i = 0; i < planes.size(); ++i) {
        float tHit;
        if (IntersectPlane(planes[i], ray.origin, ray.direction, ray.tMax, tHit)) {
            if (!kOpaqueOnly || !SeeThrough(planeMaterials[i])) return Shadow::kBlocked;
            seeThroughMet = true;
        }
    }
    // The hint's test is exactly the one its leaf would get, and entering its own box means
    // the traversal reaches that leaf, so a hit here is one the traversal would find too.
    // Only opaque primitives are ever stored as hints.
    if (occluder != kNoOccluder && HintOccludes(ray, occluder)) return Shadow::kBlocked;
    // The triangle test's shear is made at the first leaf with triangles: many rays
    // (towards the sky, through a fractal's holes) meet none.
    TriangleRay4 triangleRay;
    bool triangleRayMade = false;
    const auto makeTriangleRay = [&] {
        if (!triangleRayMade) triangleRay = TriangleRay4(ray);
        triangleRayMade = true;
    };
    SphereRay4 sphereRay;
    if (hasSpheres) sphereRay = SphereRay4(ray);
    const PrimitiveRecord* recordData = records.data();
    const TriangleBlock* blockData = blocks.data();
    const SphereBlock* sphereData = sphereBlocks.data();
    float tMax = ray.tMax;
    const bool blocked =
        bvh.Traverse<true>(ray, tMax, [&](uint32_t first, uint32_t count, float& t) {
            if (first & kTriangleBlockFlag) {
                makeTriangleRay();
                const uint32_t reference = first & kReferenceMask;
                const TriangleBlock* block = blockData + reference;
                for (uint32_t j = 0; j < count; j += 4, ++block) {
                    const int lanes = int(std::min(count - j, 4u));
                    const uint32_t candidates = kOpaqueOnly ? blockOpaque[reference + j / 4] : 0xfu;
                    uint32_t others;
                    const int lane =
                        OccludingTriangleLane(triangleRay, *block, lanes, t, candidates, others);
                    seeThroughMet = seeThroughMet || others != 0;
                    if (lane >= 0) {
                        occluder = Tag(Kind::kTriangle, block->triangle[lane]);
                        return true;
                    }
                }
                return false;
            }
            if (first & kSphereBlockFlag) {
                const uint32_t reference = first & kReferenceMask;
                const SphereBlock* block = sphereData + reference;
                for (uint32_t j = 0; j < count; j += 4, ++block) {
                    const int lanes = int(std::min(count - j, 4u));
                    const uint32_t candidates =
                        kOpaqueOnly ? sphereBlockOpaque[reference + j / 4] : 0xfu;
                    uint32_t others;
                    const int lane =
                        OccludingSphereLane(sphereRay, *block, lanes, t, candidates, others);
                    seeThroughMet = seeThroughMet || others != 0;
                    if (lane >= 0) {
                        occluder = Tag(Kind::kSphere, block->sphere[lane]);
                        return true;
                    }
                }
                return false;
            }
            for (uint32_t i = first; i < first + count; ++i) {
                const PrimitiveRecord& r = recordData[i];
                float tHit;
                TriangleHit th;
                bool hit = false;
                switch (r.GetKind()) {
                    case Kind::kSphere:
                        hit = IntersectSphere(r.Sphere(), ray.origin, ray.direction, t, tHit);
                        break;
                    case Kind::kTriangle:
                        makeTriangleRay();
                        hit = IntersectTriangle(triangleRay.ray, r.At(0), r.At(3), r.At(6), t, th);
                        break;
                    case Kind::kCone:
                        hit = IntersectCone(r.Cone(), ray.origin, ray.direction, t, tHit);
                        break;
                }
                if (hit && kOpaqueOnly && !recordOpaque[i]) {
                    seeThroughMet = true;
                } else if (hit) {
                    occluder = r.tagged;
                    return true;
                }
            }
            return false;
        });
    if (blocked) return Shadow::kBlocked;
    return seeThroughMet ? Shadow::kSeeThrough : Shadow::kOpen;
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
