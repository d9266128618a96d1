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

}  // namespace rayfarm::render
