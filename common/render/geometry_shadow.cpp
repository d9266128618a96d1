#include <algorithm>

#include "common/render/geometry.h"
#include "common/render/geometry_layout.h"

// Geometry's shadow queries: any opaque hit, the occluder hint tried first, and whether a
// see-through primitive may lie on the way.

namespace rayfarm::render {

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
                              (invDirection.y < 0.0f ? 2u : 0u) | (invDirection.z < 0.0f ? 4u : 0u);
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

// One shadow ray's any-hit query over the tree's leaves: Bvh::Traverse's leaf function, with
// the intersectors' per-ray values. It stops at an opaque hit and names it in `occluder`.
// With kOpaqueOnly it also tests the see-through primitives it meets, only to note that the
// ray may cross one.
template <bool kOpaqueOnly>
class Geometry::Impl::ShadowLeaf {
public:
    ShadowLeaf(const Impl& g, const Ray& ray, uint32_t& occluder)
        : g_(g), ray_(ray), occluder_(occluder) {
        if (g.hasSpheres) sphereRay_ = SphereRay4(ray);
    }

    bool operator()(uint32_t first, uint32_t count, float& t) {
        if (first & kTriangleBlockFlag) return TriangleBlocks(first & kReferenceMask, count, t);
        if (first & kSphereBlockFlag) return SphereBlocks(first & kReferenceMask, count, t);
        return Records(first, count, t);
    }

    bool SeeThroughMet() const { return seeThroughMet_; }

private:
    bool TriangleBlocks(uint32_t reference, uint32_t count, float t) {
        MakeTriangleRay();
        const TriangleBlock* block = g_.blocks.data() + reference;
        for (uint32_t j = 0; j < count; j += 4, ++block) {
            const int lanes = int(std::min(count - j, 4u));
            const uint32_t candidates = kOpaqueOnly ? g_.blockOpaque[reference + j / 4] : 0xfu;
            uint32_t others;
            const int lane =
                OccludingTriangleLane(triangleRay_, *block, lanes, t, candidates, others);
            seeThroughMet_ = seeThroughMet_ || others != 0;
            if (lane >= 0) {
                occluder_ = Tag(Kind::kTriangle, block->triangle[lane]);
                return true;
            }
        }
        return false;
    }

    bool SphereBlocks(uint32_t reference, uint32_t count, float t) {
        const SphereBlock* block = g_.sphereBlocks.data() + reference;
        for (uint32_t j = 0; j < count; j += 4, ++block) {
            const int lanes = int(std::min(count - j, 4u));
            const uint32_t candidates =
                kOpaqueOnly ? g_.sphereBlockOpaque[reference + j / 4] : 0xfu;
            uint32_t others;
            const int lane = OccludingSphereLane(sphereRay_, *block, lanes, t, candidates, others);
            seeThroughMet_ = seeThroughMet_ || others != 0;
            if (lane >= 0) {
                occluder_ = Tag(Kind::kSphere, block->sphere[lane]);
                return true;
            }
        }
        return false;
    }

    bool Records(uint32_t first, uint32_t count, float t) {
        for (uint32_t i = first; i < first + count; ++i) {
            const PrimitiveRecord& r = g_.records[i];
            float tHit;
            TriangleHit th;
            bool hit = false;
            switch (r.GetKind()) {
                case Kind::kSphere:
                    hit = IntersectSphere(r.Sphere(), ray_.origin, ray_.direction, t, tHit);
                    break;
                case Kind::kTriangle:
                    MakeTriangleRay();
                    hit = IntersectTriangle(triangleRay_.ray, r.At(0), r.At(3), r.At(6), t, th);
                    break;
                case Kind::kCone:
                    hit = IntersectCone(r.Cone(), ray_.origin, ray_.direction, t, tHit);
                    break;
            }
            if (hit && kOpaqueOnly && !g_.recordOpaque[i]) {
                seeThroughMet_ = true;
            } else if (hit) {
                occluder_ = r.tagged;
                return true;
            }
        }
        return false;
    }

    // The triangle test's shear is made at the first leaf with triangles: many rays
    // (towards the sky, through a fractal's holes) meet none.
    void MakeTriangleRay() {
        if (!triangleRayMade_) triangleRay_ = TriangleRay4(ray_);
        triangleRayMade_ = true;
    }

    const Impl& g_;
    const Ray& ray_;
    uint32_t& occluder_;
    bool seeThroughMet_ = false;
    TriangleRay4 triangleRay_;
    bool triangleRayMade_ = false;
    SphereRay4 sphereRay_;
};

// An any-hit query over the opaque primitives. With kOpaqueOnly, the see-through ones it meets
// do not stop the traversal and keep tMax, so it reaches every leaf the ray enters and misses
// none of them.
template <bool kOpaqueOnly>
Geometry::Shadow Geometry::Impl::ShadowOf(const Ray& ray, uint32_t& occluder) const {
    bool seeThroughPlane = false;
    for (uint32_t i = 0; i < planes.size(); ++i) {
        float tHit;
        if (IntersectPlane(planes[i], ray.origin, ray.direction, ray.tMax, tHit)) {
            if (!kOpaqueOnly || !SeeThrough(planeMaterials[i])) return Shadow::kBlocked;
            seeThroughPlane = true;
        }
    }
    // The hint's test is exactly the one its leaf would get, and entering its own box means
    // the traversal reaches that leaf, so a hit here is one the traversal would find too.
    // Only opaque primitives are ever stored as hints.
    if (occluder != kNoOccluder && HintOccludes(ray, occluder)) return Shadow::kBlocked;
    ShadowLeaf<kOpaqueOnly> leaf(*this, ray, occluder);
    float tMax = ray.tMax;
    if (bvh.Traverse<true>(ray, tMax, leaf)) return Shadow::kBlocked;
    return seeThroughPlane || leaf.SeeThroughMet() ? Shadow::kSeeThrough : Shadow::kOpen;
}

}  // namespace rayfarm::render
