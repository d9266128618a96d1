#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "common/render/geometry.h"
#include "common/render/geometry_layout.h"
#include "common/util/check.h"
#include "common/util/huge_page_allocator.h"
#include "common/util/stopwatch.h"

// Geometry's builder: which primitives enter the tree, the tree itself, and each leaf laid out
// for its intersector (triangle blocks, sphere blocks or records) with its opaque masks.

namespace rayfarm::render {
namespace {

bool IsFinite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

bool IsFinite(const Bounds3& b) { return IsFinite(b.lower) && IsFinite(b.upper); }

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

// Primitives that can never be hit (no area, non-finite) stay out of the tree, so that every
// box is finite; their ids stay reserved.
void Geometry::Impl::CollectHittable(util::LargeVector<Bounds3>& bounds,
                                     util::LargeVector<uint32_t>& tags) {
    bounds.reserve(TotalBounded());
    tags.reserve(TotalBounded());
    const auto add = [&](const Bounds3& b, Kind kind, uint32_t index) {
        if (!IsFinite(b) || b.Empty()) return;
        hasTriangles = hasTriangles || kind == Kind::kTriangle;
        hasSpheres = hasSpheres || kind == Kind::kSphere;
        bounds.push_back(b);
        tags.push_back(Tag(kind, index));
    };
    for (uint32_t i = 0; i < spheres.size(); ++i) {
        if (spheres[i].radius > 0.0f) add(Widen(SphereBounds(spheres[i])), Kind::kSphere, i);
    }
    for (const Mesh& mesh : meshes) {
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
    for (uint32_t i = 0; i < cones.size(); ++i) {
        if (cones[i].length > 0.0f) add(Widen(ConeBounds(cones[i])), Kind::kCone, i);
    }
}

// The tree's primitives in leaf order: leaf position i holds the primitive tags[order[i]].
struct LeafOrder {
    const util::LargeVector<uint32_t>& tags;
    const std::vector<uint32_t>& order;

    uint32_t TaggedAt(uint32_t i) const { return tags[order[i]]; }
    Kind KindAt(uint32_t i) const { return Kind(TaggedAt(i) >> kKindShift); }
    uint32_t IndexAt(uint32_t i) const { return TaggedAt(i) & kIndexMask; }

    // Blocks for a leaf of one kind that has them, records for any other.
    LeafLayout LayoutOf(uint32_t first, uint32_t count) const {
        const Kind kind = KindAt(first);
        for (uint32_t i = first + 1; i < first + count; ++i) {
            if (KindAt(i) != kind) return LeafLayout::kRecords;
        }
        return kind == Kind::kTriangle ? LeafLayout::kTriangleBlocks
               : kind == Kind::kSphere ? LeafLayout::kSphereBlocks
                                       : LeafLayout::kRecords;
    }
};

namespace {

// Appends a leaf's primitives to `blocks`, four to a block, and returns the leaf's reference.
// fillLane puts one primitive (its index among its kind) into a lane.
template <typename Block, typename FillLane>
uint32_t AppendBlocks(util::LargeVector<Block>& blocks, uint32_t flag, const LeafOrder& leaves,
                      uint32_t first, uint32_t count, const FillLane& fillLane) {
    const uint32_t reference = uint32_t(blocks.size()) | flag;
    for (uint32_t j = 0; j < count; j += 4) {
        Block& block = blocks.emplace_back();  // value-initialised: empty lanes are zero
        for (uint32_t lane = 0; lane < 4 && j + lane < count; ++lane) {
            fillLane(block, lane, leaves.IndexAt(first + j + lane));
        }
    }
    return reference;
}

}  // namespace

uint32_t Geometry::Impl::AppendTriangleBlocks(const LeafOrder& leaves, uint32_t first,
                                              uint32_t count) {
    return AppendBlocks(blocks, kTriangleBlockFlag, leaves, first, count,
                        [&](TriangleBlock& block, uint32_t lane, uint32_t triangle) {
                            const std::array<Vec3, 3> p = TriangleVertices(triangle);
                            for (int vertex = 0; vertex < 3; ++vertex) {
                                for (int axis = 0; axis < 3; ++axis) {
                                    block.p[vertex][axis][lane] = p[vertex][axis];
                                }
                            }
                            block.triangle[lane] = triangle;
                        });
}

uint32_t Geometry::Impl::AppendSphereBlocks(const LeafOrder& leaves, uint32_t first,
                                            uint32_t count) {
    return AppendBlocks(sphereBlocks, kSphereBlockFlag, leaves, first, count,
                        [&](SphereBlock& block, uint32_t lane, uint32_t sphere) {
                            const SphereShape& shape = spheres[sphere];
                            for (int axis = 0; axis < 3; ++axis) {
                                block.center[axis][lane] = shape.center[axis];
                            }
                            block.radius[lane] = shape.radius;
                            block.sphere[lane] = sphere;
                        });
}

uint32_t Geometry::Impl::AppendRecords(const LeafOrder& leaves, uint32_t first, uint32_t count) {
    const uint32_t reference = uint32_t(records.size());
    for (uint32_t i = first; i < first + count; ++i)
        records.push_back(RecordOf(leaves.TaggedAt(i)));
    return reference;
}

// Each leaf becomes triangle blocks, sphere blocks or records, read straight from the shapes'
// arrays, and the tree points at them. The arrays are counted first and allocated once at
// their size. Before, every primitive was first copied in leaf order, and the blocks were
// grown by doubling, then shrunk: copied about twice, their fresh pages faulted in each time.
// That made the layout cost three quarters as much as building the tree (1.3M triangles;
// bench/NOTES.md, change 30).
void Geometry::Impl::LayOutLeaves(const LeafOrder& leaves) {
    size_t triangleBlockCount = 0, sphereBlockCount = 0, recordCount = 0;
    bvh.ForEachLeaf([&](uint32_t first, uint32_t count) {
        const size_t blocksOfFour = (count + 3) / 4;
        switch (leaves.LayoutOf(first, count)) {
            case LeafLayout::kTriangleBlocks:
                triangleBlockCount += blocksOfFour;
                break;
            case LeafLayout::kSphereBlocks:
                sphereBlockCount += blocksOfFour;
                break;
            case LeafLayout::kRecords:
                recordCount += count;
                break;
        }
    });
    blocks.reserve(triangleBlockCount);
    sphereBlocks.reserve(sphereBlockCount);
    records.reserve(recordCount);

    bvh.RemapLeaves([&](uint32_t first, uint32_t count) -> uint32_t {
        switch (leaves.LayoutOf(first, count)) {
            case LeafLayout::kTriangleBlocks:
                return AppendTriangleBlocks(leaves, first, count);
            case LeafLayout::kSphereBlocks:
                return AppendSphereBlocks(leaves, first, count);
            case LeafLayout::kRecords:
                break;
        }
        return AppendRecords(leaves, first, count);
    });
    RAYFARM_CHECK(blocks.size() == triangleBlockCount && sphereBlocks.size() == sphereBlockCount &&
                  records.size() == recordCount);
    RAYFARM_CHECK(blocks.size() <= kReferenceMask && sphereBlocks.size() <= kReferenceMask &&
                  records.size() <= kReferenceMask);
}

void Geometry::Build() {
    Impl& g = *impl_;
    RAYFARM_CHECK(!g.built);
    RAYFARM_CHECK(g.TotalBounded() <= kIndexMask);
    util::Stopwatch stopwatch;

    util::LargeVector<Bounds3> bounds;
    util::LargeVector<uint32_t> tags;
    g.CollectHittable(bounds, tags);
    const std::vector<uint32_t> order = g.bvh.Build(bounds, BvhBuildOptions{});
    g.bvh.ReleaseBinaryNodes();  // the traversal reads only the wide tree
    bounds = {};
    g.LayOutLeaves(LeafOrder{tags, order});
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

}  // namespace rayfarm::render
