#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/geometry/bounds.h"
#include "common/geometry/ray.h"

namespace rayfarm::render {

// What the integrator needs to know about the nearest surface a ray hits.
struct SurfaceHit {
    float t = kInfinity;
    Vec3 position;         // on the surface (re-projected where that reduces error)
    Vec3 geometricNormal;  // unit; the surface's own orientation (outward, or by winding)
    Vec3 shadingNormal;    // unit; interpolated on smooth meshes, same side as geometricNormal
    Vec2 uv;               // texture coordinates by the primitive's own mapping
    uint32_t material = 0;
    // A stable id, for checksums and tests: spheres in the order added (0 .. S-1), then the
    // triangles of all meshes in the order added, then cones, then planes. Primitives that can
    // never be hit (zero area, zero radius, non-finite) keep their ids but are never reported.
    uint32_t primitive = 0;
};

struct GeometryStats {
    size_t primitives = 0;  // bounded primitives in the BVH (planes excluded)
    size_t planes = 0;
    size_t bvhNodes = 0;
    size_t bvhBytes = 0;  // nodes + primitive index arrays + primitive data
    double buildSeconds = 0;
    const char* traversalSimd = "";  // "avx" or "sse": the node test this process uses
    // Of a whole World (WorldGeometryStats): the see-through primitives it keeps in a second
    // tree too, whose bytes and build time the figures above include.
    size_t seeThroughPrimitives = 0;
};

// All the shapes of a world in single precision, with a bounding volume hierarchy over the
// bounded ones (spheres, triangles, cones) and a flat list of infinite planes beside it.
// Fill with Add*, call Build once, then query from any number of threads. Adding after Build,
// querying shapes that were not built, or a mesh with out-of-range indices is a programming
// error (CHECK); a Geometry with nothing in it may be queried without Build and hits nothing.
class Geometry {
public:
    Geometry();
    ~Geometry();
    Geometry(Geometry&&) noexcept;
    Geometry& operator=(Geometry&&) noexcept;

    void AddSphere(const Vec3& center, float radius, uint32_t material);
    // Unit normal; uAxis/vAxis give the texture mapping (uv = dot(p - point, axis)).
    void AddPlane(const Vec3& point, const Vec3& normal, const Vec3& uAxis, const Vec3& vAxis,
                  uint32_t material);
    // normals and uvs are empty or one per position; three indices per triangle.
    void AddMesh(std::vector<Vec3> positions, std::vector<Vec3> normals, std::vector<Vec2> uvs,
                 std::vector<uint32_t> indices, uint32_t material);
    // An open truncated cone (no caps) between two circles.
    void AddCone(const Vec3& base, float baseRadius, const Vec3& apex, float apexRadius,
                 uint32_t material);

    // Materials whose surfaces let light through: Occluded counts only the other, opaque,
    // primitives, and shadow rays look through the see-through ones separately (World's
    // seeThrough). Call before Build; a material beyond the vector is opaque.
    void MarkSeeThrough(std::vector<bool> seeThroughByMaterial);

    void Build();

    // The nearest hit with t in (0, ray.tMax); false if none. With HitUv::kSkip the uv is
    // left 0: only textured materials read it, and a sphere's or cone's costs an atan2.
    enum class HitUv { kFill, kSkip };
    bool Intersect(const Ray& ray, SurfaceHit& hit, HitUv uv = HitUv::kFill) const;
    // Intersect for two rays at once, their traversals interleaved (Bvh::TraversePair): the
    // same hits, sooner for independent rays. anyA and anyB are Intersect's results.
    void IntersectPair(const Ray& a, SurfaceHit& hitA, bool& anyA, const Ray& b, SurfaceHit& hitB,
                       bool& anyB, HitUv uv = HitUv::kFill) const;
    // The same nearest hit's t and SurfaceHit::primitive only, without the surface (position,
    // normals, uv) that Intersect derives from it: for measuring the ray kernel on its own.
    bool IntersectPrimitive(const Ray& ray, float& t, uint32_t& primitive) const;
    // Whether an opaque primitive (any not marked see-through) is hit with t in (0, ray.tMax);
    // stops at the first hit found.
    bool Occluded(const Ray& ray) const;
    // The same answer, trying first `occluder`: kNoOccluder or what an earlier call stored
    // there. On true it names the primitive found (unchanged if a plane occludes). Rays that
    // neighbouring rays' occluder blocks too skip the traversal: a per-light "shadow cache"
    // (POV-Ray's light buffer keeps the last object that blocked each light). The hint can
    // only change how soon the answer comes, never the answer (see HintOccludes).
    static constexpr uint32_t kNoOccluder = 0xffffffffu;
    bool Occluded(const Ray& ray, uint32_t& occluder) const;
    // Occluded's query, telling apart the rays no opaque primitive blocks: kSeeThrough if a
    // see-through primitive may lie on the way (the test of every one that does hit said
    // so), kOpen if none does. The hint works as for Occluded.
    enum class Shadow { kOpen, kSeeThrough, kBlocked };
    Shadow ShadowOf(const Ray& ray, uint32_t& occluder) const;

    // Where a ray crosses a surface: for filtering a shadow ray through see-through ones.
    // No initialisers: the integrator keeps an array of them per shadow ray, written before
    // it is read.
    struct Crossing {
        float t;
        uint32_t primitive;  // SurfaceHit::primitive's id
        uint32_t material;
    };
    // Whether the built tree holds spheres only (no triangles, cones or planes), the shapes
    // SphereCrossings answers for.
    bool SpheresOnly() const;
    // Every root with t in (0, ray.tMax) of every sphere, nearest first (equal t: lower id
    // first), in `out`; the nearest out.size() of them if there are more. Returns how many.
    // Only where SpheresOnly.
    size_t SphereCrossings(const Ray& ray, std::span<Crossing> out) const;

    // Which shape a SurfaceHit::primitive id names: its kind and its index among the shapes
    // of that kind, in the order added; a triangle's index is within its mesh, the mesh's
    // among the meshes. For reports (rayfarm trace), not for the hot path.
    enum class ShapeKind { kSphere, kTriangle, kCone, kPlane };
    struct ShapeName {
        ShapeKind kind = ShapeKind::kSphere;
        uint32_t index = 0;
        uint32_t mesh = 0;  // a triangle's
    };
    ShapeName ShapeOf(uint32_t primitive) const;

    Bounds3 BoundedExtent() const;  // of all bounded primitives
    GeometryStats Stats() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace rayfarm::render
