#pragma once

// Geometry's private state: how its primitives are stored, tagged and laid out in the BVH's
// leaves. Shared by the files that build and query a Geometry (geometry_build.cpp,
// geometry_nearest.cpp, geometry_shadow.cpp, geometry_crossings.cpp, geometry.cpp), as Embree
// keeps one file per builder, traverser and intersector; included by nothing else.
// Everything here is inline so that the queries compile as they did in one file.

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "common/render/bvh.h"
#include "common/render/cone.h"
#include "common/render/geometry.h"
#include "common/render/plane.h"
#include "common/render/sphere.h"
#include "common/render/sphere4.h"
#include "common/render/triangle.h"
#include "common/render/triangle4.h"
#include "common/util/check.h"
#include "common/util/huge_page_allocator.h"

namespace rayfarm::render {

enum class Kind : uint32_t { kSphere = 0, kTriangle = 1, kCone = 2 };

constexpr uint32_t kKindShift = 30;
constexpr uint32_t kIndexMask = (1u << kKindShift) - 1;
constexpr uint32_t kNoRecord = 0xffffffffu;
// A leaf reference is the index of its first TriangleBlock, SphereBlock or PrimitiveRecord,
// told apart by these bits.
constexpr uint32_t kTriangleBlockFlag = 1u << 31;
constexpr uint32_t kSphereBlockFlag = 1u << 30;
constexpr uint32_t kReferenceMask = kSphereBlockFlag - 1;

inline uint32_t Tag(Kind kind, uint32_t index) { return uint32_t(kind) << kKindShift | index; }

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

// Boxes computed with rounding (c - r, a square root) may end half an ulp inside the surface;
// widen them by a few ulps of their largest coordinate so that the BVH never culls what the
// intersector would hit. Triangle boxes are exact (min/max of the vertices) and stay as they are.
inline Bounds3 Widen(Bounds3 b) {
    const Vec3 magnitude = glm::max(glm::abs(b.lower), glm::abs(b.upper));
    const float pad = std::max({magnitude.x, magnitude.y, magnitude.z}) * 0x1p-20f;
    b.lower -= Vec3(pad);
    b.upper += Vec3(pad);
    return b;
}

struct LeafOrder;  // the builder's view of the tree's primitives (geometry_build.cpp)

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

    // The builder (geometry_build.cpp), in the order Build calls it.
    void CollectHittable(util::LargeVector<Bounds3>& bounds, util::LargeVector<uint32_t>& tags);
    void LayOutLeaves(const LeafOrder& leaves);
    uint32_t AppendTriangleBlocks(const LeafOrder& leaves, uint32_t first, uint32_t count);
    uint32_t AppendSphereBlocks(const LeafOrder& leaves, uint32_t first, uint32_t count);
    uint32_t AppendRecords(const LeafOrder& leaves, uint32_t first, uint32_t count);
    PrimitiveRecord RecordOf(uint32_t tagged) const;
    void FillOpaqueMasks();

    // The nearest-hit traverser and its leaf intersector (geometry_nearest.cpp).
    struct Nearest;
    class NearestLeaf;
    void FindNearest(const Ray& ray, Nearest& out) const;
    void FindNearestPair(const Ray& a, Nearest& outA, const Ray& b, Nearest& outB) const;
    bool SurfaceOf(const Ray& ray, const Nearest& found, SurfaceHit& hit, HitUv uv) const;
    uint32_t PrimitiveId(const Nearest& nearest) const;
    void FillTriangleHit(uint32_t triangle, const TriangleHit& th, const Ray& ray,
                         SurfaceHit& hit) const;

    // The shadow (any-hit) traverser and its leaf intersector (geometry_shadow.cpp).
    template <bool kOpaqueOnly>
    class ShadowLeaf;
    template <bool kOpaqueOnly>
    Shadow ShadowOf(const Ray& ray, uint32_t& occluder) const;
    static bool EntersOwnBox(const Ray& ray, const Bounds3& box);
    // Whether the bounded primitive `tagged` is hit with t in (0, ray.tMax) and the traversal
    // would reach it.
    bool HintOccludes(const Ray& ray, uint32_t tagged) const;
};

}  // namespace rayfarm::render
