#include <algorithm>
#include <cmath>

#include "common/render/geometry.h"
#include "common/render/geometry_layout.h"

// Geometry's nearest-hit queries: the leaf intersector over blocks and records, the planes
// beside the tree, and the surface (position, normals, uv, material) of the hit found.

namespace rayfarm::render {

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
        const Vec3 n =
            th.b0 * mesh.normals[v[0]] + th.b1 * mesh.normals[v[1]] + th.b2 * mesh.normals[v[2]];
        const float length = glm::length(n);
        if (length > 0.0f && std::isfinite(length)) {
            const Vec3 unit = n / length;
            hit.shadingNormal = glm::dot(unit, ng) < 0.0f ? -unit : unit;
        }
    }
    hit.uv = mesh.uvs.empty()
                 ? Vec2(th.b1, th.b2)
                 : th.b0 * mesh.uvs[v[0]] + th.b1 * mesh.uvs[v[1]] + th.b2 * mesh.uvs[v[2]];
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

}  // namespace rayfarm::render
