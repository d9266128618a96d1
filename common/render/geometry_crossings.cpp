#include <algorithm>
#include <span>

#include "common/render/geometry.h"
#include "common/render/geometry_layout.h"
#include "common/util/check.h"

// Every crossing of a shadow ray through a tree of spheres, nearest first: for filtering the
// ray through see-through ones all at once.

namespace rayfarm::render {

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

}  // namespace rayfarm::render
