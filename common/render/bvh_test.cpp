#include "common/render/bvh.h"
#include "common/render/test_random.h"
#include "common/render/traversal_simd.h"
#include "common/render/triangle4.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "common/render/cone.h"
#include "common/render/geometry.h"
#include "common/render/sphere.h"
#include "common/render/triangle.h"
#include "common/util/rng.h"
#include "common/util/stopwatch.h"

namespace rayfarm::render {
namespace {

using test::TestRandom;

// The same primitives as a Geometry, tested one after the other in id order with the same
// intersectors: the BVH must find exactly what this finds.
struct BruteForce {
    std::vector<SphereShape> spheres;
    std::vector<std::array<Vec3, 3>> triangles;
    std::vector<ConeShape> cones;

    // Nearest t in (0, tMax), the lowest id on a tie; false if none.
    bool Intersect(const Ray& ray, float& tBest, uint32_t& id) const {
        const TriangleRay triangleRay(ray);
        tBest = ray.tMax;
        bool any = false;
        uint32_t next = 0;
        for (const SphereShape& s : spheres) {
            float t;
            if (IntersectSphere(s, ray.origin, ray.direction, tBest, t)) {
                tBest = t, id = next, any = true;
            }
            ++next;
        }
        for (const auto& tri : triangles) {
            TriangleHit hit;
            if (IntersectTriangle(triangleRay, tri[0], tri[1], tri[2], tBest, hit)) {
                tBest = hit.t, id = next, any = true;
            }
            ++next;
        }
        for (const ConeShape& c : cones) {
            float t;
            if (IntersectCone(c, ray.origin, ray.direction, tBest, t)) {
                tBest = t, id = next, any = true;
            }
            ++next;
        }
        return any;
    }
};

// Random spheres, cones and small triangles (in three meshes) in [-10, 10]^3, added to both.
void RandomScene(uint64_t seed, int triangles, int spheres, int cones, Geometry& g,
                 BruteForce& reference) {
    TestRandom random(seed);
    for (int i = 0; i < spheres; ++i) {
        const Vec3 c = random.InBox(-10, 10);
        const float r = random.Uniform(0.05f, 0.8f);
        g.AddSphere(c, r, 1);
        reference.spheres.push_back({c, r});
    }
    for (int mesh = 0; mesh < 3; ++mesh) {
        std::vector<Vec3> positions;
        std::vector<uint32_t> indices;
        for (int i = mesh; i < triangles; i += 3) {
            const Vec3 c = random.InBox(-10, 10);
            const float size = random.Uniform(0.3f, 1.5f);
            std::array<Vec3, 3> tri;
            for (Vec3& p : tri) p = c + size * random.UnitVector();
            for (const Vec3& p : tri) {
                indices.push_back(uint32_t(positions.size()));
                positions.push_back(p);
            }
            reference.triangles.push_back(tri);
        }
        g.AddMesh(std::move(positions), {}, {}, std::move(indices), 2);
    }
    for (int i = 0; i < cones; ++i) {
        const Vec3 base = random.InBox(-10, 10);
        const Vec3 apex = base + random.Uniform(0.2f, 2.0f) * random.UnitVector();
        const float r0 = random.Uniform(0, 0.6f);
        const float r1 = i % 4 == 0 ? 0.0f : random.Uniform(0, 0.6f);
        g.AddCone(base, r0, apex, r1, 3);
        reference.cones.push_back(MakeCone(base, r0, apex, r1));
    }
    g.Build();
}

TEST(Bvh, MatchesBruteForceOnRandomPrimitives) {
    Geometry g;
    BruteForce reference;
    RandomScene(11, 3000, 300, 100, g, reference);
    ASSERT_EQ(g.Stats().primitives, 3400u);

    TestRandom random(12);
    int hits = 0;
    for (int i = 0; i < 4000; ++i) {
        Ray ray{random.InBox(-12, 12), random.UnitVector(),
                i % 4 == 0 ? random.Uniform(0.1f, 10) : kInfinity};
        float t;
        uint32_t id = 0;
        const bool expected = reference.Intersect(ray, t, id);
        SurfaceHit hit;
        ASSERT_EQ(g.Intersect(ray, hit), expected) << "ray " << i;
        ASSERT_EQ(g.Occluded(ray), expected) << "ray " << i;
        if (!expected) continue;
        ++hits;
        EXPECT_EQ(hit.primitive, id) << "ray " << i;
        EXPECT_EQ(hit.t, t) << "ray " << i;  // the same function on the same floats
    }
    EXPECT_GT(hits, 1000);
    EXPECT_LT(hits, 4000);
}

TEST(Bvh, BuildIsDeterministic) {
    Geometry a, b;
    BruteForce unused;
    RandomScene(21, 2000, 100, 50, a, unused);
    RandomScene(21, 2000, 100, 50, b, unused);
    EXPECT_EQ(a.Stats().bvhNodes, b.Stats().bvhNodes);

    TestRandom random(22);
    std::vector<Bounds3> boxes;
    for (int i = 0; i < 5000; ++i) {
        const Vec3 c = random.InBox(-100, 100);
        boxes.push_back({c - random.InBox(0, 3), c + random.InBox(0, 3)});
    }
    Bvh first, second;
    const std::vector<uint32_t> firstOrder = first.Build(boxes);
    const std::vector<uint32_t> secondOrder = second.Build(boxes);
    EXPECT_EQ(firstOrder, secondOrder);
    ASSERT_EQ(first.Nodes().size(), second.Nodes().size());
    EXPECT_EQ(std::memcmp(first.Nodes().data(), second.Nodes().data(),
                          first.Nodes().size() * sizeof(BvhNode)),
              0);
}

// Structure: depth-first order, children inside parents, small leaves, every primitive in
// exactly one leaf, and the leaf's box holds the primitive's box.
void ExpectWellFormed(const Bvh& bvh, const std::vector<Bounds3>& boxes,
                      const std::vector<uint32_t>& order) {
    const auto& nodes = bvh.Nodes();
    ASSERT_EQ(order.size(), boxes.size());
    std::vector<int> seen(boxes.size(), 0);
    std::vector<int> covered(boxes.size(), 0);
    std::vector<int> reached(nodes.size(), 0);
    const auto contains = [](const BvhNode& outer, const Vec3& lo, const Vec3& hi) {
        return glm::all(glm::lessThanEqual(outer.lower, lo)) &&
               glm::all(glm::greaterThanEqual(outer.upper, hi));
    };
    std::vector<uint32_t> pending{0};
    while (!pending.empty()) {
        const uint32_t i = pending.back();
        pending.pop_back();
        ASSERT_LT(i, nodes.size());
        ++reached[i];
        const BvhNode& node = nodes[i];
        if (node.IsLeaf()) {
            EXPECT_LE(node.count, BvhBuildOptions{}.maxLeafPrimitives);
            for (uint32_t k = node.offset; k < node.offset + node.count; ++k) {
                ASSERT_LT(k, order.size());
                ++covered[k];
                EXPECT_TRUE(contains(node, boxes[order[k]].lower, boxes[order[k]].upper));
            }
        } else {
            ASSERT_LT(node.offset, nodes.size());
            EXPECT_GT(node.offset, i + 1);
            EXPECT_LT(node.axis, 3);
            for (uint32_t child : {i + 1, node.offset}) {
                EXPECT_TRUE(contains(node, nodes[child].lower, nodes[child].upper));
                pending.push_back(child);
            }
        }
    }
    for (size_t i = 0; i < nodes.size(); ++i) EXPECT_EQ(reached[i], 1) << i;
    for (uint32_t index : order) ++seen[index];
    for (size_t i = 0; i < boxes.size(); ++i) {
        EXPECT_EQ(seen[i], 1) << i;
        EXPECT_EQ(covered[i], 1) << i;
    }
    EXPECT_LT(bvh.Depth(), Bvh::kStackSize);
}

// Whether the ray meets the box with t in (0, inf), in double precision: the reference for
// the traversal's conservative float slab test.
bool RayMeetsBox(const Ray& ray, const Bounds3& box) {
    double t0 = 0, t1 = INFINITY;
    for (int axis = 0; axis < 3; ++axis) {
        const double o = ray.origin[axis], d = ray.direction[axis];
        if (d == 0) {
            if (o < box.lower[axis] || o > box.upper[axis]) return false;
            continue;
        }
        double a = (box.lower[axis] - o) / d, b = (box.upper[axis] - o) / d;
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
    }
    return t0 <= t1;
}

std::vector<TraversalSimd> SimdKinds() {
    std::vector<TraversalSimd> kinds = {TraversalSimd::kSse};
    if (CpuHasAvx()) kinds.push_back(TraversalSimd::kAvx);
    return kinds;
}

// Every primitive whose box the ray meets is handed to the leaf function, with either node
// test.
void ExpectTraversalIsConservative(const Bvh& tree, const std::vector<Bounds3>& boxes,
                                   const std::vector<uint32_t>& order, uint64_t seed,
                                   const Bounds3& region) {
    for (const TraversalSimd simd : SimdKinds()) {
        SCOPED_TRACE(TraversalSimdName(simd));
        Bvh bvh = tree;
        bvh.SetSimd(simd);
        TestRandom random(seed);
        for (int i = 0; i < 500; ++i) {
            Vec3 origin;
            for (int axis = 0; axis < 3; ++axis) {
                origin[axis] = random.Uniform(region.lower[axis], region.upper[axis]);
            }
            Vec3 direction = random.UnitVector();
            if (i % 10 == 0) {  // along an axis: two inverse components are infinite
                direction = Vec3(0.0f);
                direction[i % 3] = i % 20 ? 1.0f : -1.0f;
            }
            const Ray ray{origin, direction};
            std::vector<char> visited(boxes.size(), 0);
            float tMax = kInfinity;
            const bool stopped =
                bvh.Traverse(ray, tMax, [&](uint32_t first, uint32_t count, float&) {
                    for (uint32_t k = first; k < first + count; ++k) visited[order[k]] = 1;
                    return false;
                });
            EXPECT_FALSE(stopped);
            for (size_t k = 0; k < boxes.size(); ++k) {
                if (RayMeetsBox(ray, boxes[k])) {
                    EXPECT_TRUE(visited[k]) << "ray " << i << " box " << k;
                }
            }
        }
    }
}

// Boxes of up to 3 units around random centres in [-10, 10]^3, overlapping a lot.
std::vector<Bounds3> OverlappingBoxes(TestRandom& random, int count) {
    std::vector<Bounds3> boxes;
    for (int i = 0; i < count; ++i) {
        const Vec3 c = random.InBox(-10, 10);
        boxes.push_back({c - random.InBox(0, 1.5f), c + random.InBox(0, 1.5f)});
    }
    return boxes;
}

// A leaf as a traversal hands it over, with the tMax of that moment.
struct LeafVisit {
    uint32_t first, count;
    float tMax;
    bool operator==(const LeafVisit&) const = default;
};

// Now and then a "hit" at a distance that depends on the leaf only: lowers t as a nearest-hit
// query's leaf function does.
void HitSomeLeaves(uint32_t first, float& t) {
    const float distance = float((first * 2654435761u) % 4000u) / 100.0f;
    if (first % 3 == 0 && distance < t) t = distance;
}

// The SSE and AVX node tests must walk the tree identically, pruning included, or a farm of
// mixed machines would not give the same bytes: the leaves come in the same order with the
// same tMax, for nearest-hit walks whose leaf function lowers tMax and any-hit walks that
// stop.
TEST(Bvh, SseAndAvxNodeTestsVisitTheSameLeavesInTheSameOrder) {
    if (!CpuHasAvx()) GTEST_SKIP() << "no AVX on this CPU";
    TestRandom random(57);
    const std::vector<Bounds3> boxes = OverlappingBoxes(random, 4000);
    Bvh bvh;
    bvh.Build(boxes);
    const auto walk = [&](TraversalSimd simd, const Ray& ray, bool anyHit) {
        Bvh copy = bvh;
        copy.SetSimd(simd);
        std::vector<LeafVisit> visits;
        float tMax = ray.tMax;
        const auto leaf = [&](uint32_t first, uint32_t count, float& t) {
            visits.push_back({first, count, t});
            HitSomeLeaves(first, t);
            return anyHit && visits.size() == 5;
        };
        if (anyHit) {
            copy.Traverse<true>(ray, tMax, leaf);
        } else {
            copy.Traverse(ray, tMax, leaf);
        }
        return visits;
    };
    size_t totalVisits = 0;
    for (int i = 0; i < 2000; ++i) {
        const Vec3 origin = random.InBox(-12, 12);
        Vec3 direction = random.UnitVector();
        if (i % 10 == 0) {
            direction = Vec3(0.0f);
            direction[i % 3] = i % 20 ? 1.0f : -1.0f;
        } else if (i % 2 == 1) {
            // Through a box corner, where rounding decides whether the box is entered.
            const Bounds3& box = boxes[size_t(i) % boxes.size()];
            const Vec3 corner(i & 2 ? box.lower.x : box.upper.x, i & 4 ? box.lower.y : box.upper.y,
                              i & 8 ? box.lower.z : box.upper.z);
            if (corner == origin) continue;
            direction = glm::normalize(corner - origin);
        }
        const Ray ray{origin, direction, i % 4 == 0 ? random.Uniform(1, 30) : kInfinity};
        for (const bool anyHit : {false, true}) {
            const std::vector<LeafVisit> sse = walk(TraversalSimd::kSse, ray, anyHit);
            ASSERT_TRUE(sse == walk(TraversalSimd::kAvx, ray, anyHit)) << "ray " << i;
            totalVisits += sse.size();
        }
    }
    EXPECT_GT(totalVisits, 10000u);
}

// Interleaving two traversals changes nothing for either ray: each visits the leaves it
// visits alone, in the same order, with the same tMax, whichever finishes first.
TEST(Bvh, TraversePairVisitsForEachRayWhatTraverseVisits) {
    TestRandom random(61);
    Bvh bvh;
    bvh.Build(OverlappingBoxes(random, 3000));
    const auto recorder = [](std::vector<LeafVisit>& visits) {
        return [&visits](uint32_t first, uint32_t count, float& t) {
            visits.push_back({first, count, t});
            HitSomeLeaves(first, t);
            return false;
        };
    };
    std::vector<TraversalSimd> simds{TraversalSimd::kSse};
    if (CpuHasAvx()) simds.push_back(TraversalSimd::kAvx);
    size_t totalVisits = 0;
    for (const TraversalSimd simd : simds) {
        bvh.SetSimd(simd);
        for (int i = 0; i < 1000; ++i) {
            // The second ray of every fourth pair starts outside the scene looking away, so that
            // one traversal ends long before the other.
            const Ray a{random.InBox(-12, 12), random.UnitVector(),
                        i % 5 == 0 ? random.Uniform(1, 30) : kInfinity};
            const Ray b = i % 4 == 0 ? Ray{Vec3(0, 40, 0), Vec3(0, 1, 0), kInfinity}
                                     : Ray{random.InBox(-12, 12), random.UnitVector(), kInfinity};
            std::vector<LeafVisit> aloneA, aloneB, pairedA, pairedB;
            float tA = a.tMax, tB = b.tMax;
            bvh.Traverse(a, tA, recorder(aloneA));
            bvh.Traverse(b, tB, recorder(aloneB));
            float pA = a.tMax, pB = b.tMax;
            const auto leafA = recorder(pairedA);
            const auto leafB = recorder(pairedB);
            if (i % 2 == 0) {
                bvh.TraversePair(a, pA, leafA, b, pB, leafB);
            } else {
                bvh.TraversePair(b, pB, leafB, a, pA, leafA);
            }
            ASSERT_TRUE(pairedA == aloneA) << "ray pair " << i;
            ASSERT_TRUE(pairedB == aloneB) << "ray pair " << i;
            ASSERT_EQ(pA, tA);
            ASSERT_EQ(pB, tB);
            totalVisits += aloneA.size() + aloneB.size();
        }
    }
    EXPECT_GT(totalVisits, 10000u);
}

TEST(Bvh, TreeIsWellFormedAndTraversalConservative) {
    TestRandom random(31);
    std::vector<Bounds3> boxes;
    for (int i = 0; i < 3000; ++i) {
        const Vec3 c = random.InBox(-50, 50);
        boxes.push_back({c - random.InBox(0, 2), c + random.InBox(0, 2)});
    }
    // Flat boxes too: axis-aligned triangles have them.
    for (int i = 0; i < 200; ++i) {
        Bounds3 flat{random.InBox(-50, 50), Vec3(0)};
        flat.upper = flat.lower + random.InBox(0, 2);
        flat.upper[i % 3] = flat.lower[i % 3];
        boxes.push_back(flat);
    }
    Bvh bvh;
    const std::vector<uint32_t> order = bvh.Build(boxes);
    ExpectWellFormed(bvh, boxes, order);
    ExpectTraversalIsConservative(bvh, boxes, order, 32, {Vec3(-60), Vec3(60)});
}

TEST(Bvh, IdenticalCentroidsAndExponentialSpacingStayShallow) {
    {
        std::vector<Bounds3> boxes(1000, Bounds3{Vec3(1), Vec3(2)});
        for (int i = 0; i < 1000; ++i) {  // the same centre, growing boxes
            boxes.push_back({Vec3(1.5f - 0.001f * float(i)), Vec3(1.5f + 0.001f * float(i))});
        }
        boxes.erase(boxes.begin() + 1000);  // drop the one of size 0: boxes must not be empty
        Bvh bvh;
        const std::vector<uint32_t> order = bvh.Build(boxes);
        ExpectWellFormed(bvh, boxes, order);
        EXPECT_LE(bvh.Depth(), 12);  // halving by count: ceil(log2(1999 / 8)) + 1 = 9
        ExpectTraversalIsConservative(bvh, boxes, order, 41, {Vec3(-3), Vec3(3)});
    }
    {
        // Centroids at 2^(i/8): every SAH plane peels a few off the top; the depth limit
        // must take over before the traversal stack runs out.
        std::vector<Bounds3> boxes;
        for (int i = 0; i < 900; ++i) {
            const float x = std::exp2(float(i) / 8.0f);
            boxes.push_back({Vec3(x, 0, 0), Vec3(x * 1.01f, 1, 1)});
        }
        Bvh bvh;
        const std::vector<uint32_t> order = bvh.Build(boxes);
        ExpectWellFormed(bvh, boxes, order);
        EXPECT_LT(bvh.Depth(), Bvh::kStackSize);
    }
}

TEST(Bvh, EmptyAndPlaneOnlyGeometry) {
    {
        const Geometry neverBuilt;  // as in a default World
        SurfaceHit hit;
        EXPECT_FALSE(neverBuilt.Intersect({Vec3(0), Vec3(0, 0, -1)}, hit));
        EXPECT_FALSE(neverBuilt.Occluded({Vec3(0), Vec3(0, 0, -1)}));
    }
    {
        Geometry g;
        g.Build();
        SurfaceHit hit;
        const Ray ray{Vec3(0), Vec3(0, 0, -1)};
        EXPECT_FALSE(g.Intersect(ray, hit));
        EXPECT_FALSE(g.Occluded(ray));
        EXPECT_TRUE(g.BoundedExtent().Empty());
        const GeometryStats stats = g.Stats();
        EXPECT_EQ(stats.primitives, 0u);
        EXPECT_EQ(stats.planes, 0u);
        EXPECT_EQ(stats.bvhNodes, 0u);
        EXPECT_EQ(stats.bvhBytes, 0u);
    }
    {
        Geometry g;
        g.AddPlane({0, -1, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, 4);
        g.AddMesh({}, {}, {}, {}, 0);  // an empty mesh is allowed and adds nothing
        g.Build();
        SurfaceHit hit;
        ASSERT_TRUE(g.Intersect({Vec3(0), Vec3(0, -1, 0)}, hit));
        EXPECT_EQ(hit.primitive, 0u);
        EXPECT_EQ(hit.material, 4u);
        EXPECT_TRUE(g.Occluded({Vec3(0), Vec3(0, -1, 0)}));
        EXPECT_FALSE(g.Occluded({Vec3(0), Vec3(0, 1, 0)}));
        EXPECT_TRUE(g.BoundedExtent().Empty());
        EXPECT_EQ(g.Stats().planes, 1u);
        EXPECT_EQ(g.Stats().primitives, 0u);
    }
}

TEST(Bvh, SinglePrimitive) {
    Geometry g;
    g.AddMesh({{0, 0, -2}, {1, 0, -2}, {0, 1, -2}}, {}, {}, {0, 1, 2}, 0);
    g.Build();
    const GeometryStats stats = g.Stats();
    EXPECT_EQ(stats.primitives, 1u);
    EXPECT_EQ(stats.bvhNodes, 1u);
    // One wide node and the leaf's block of four triangle slots.
    EXPECT_EQ(stats.bvhBytes, sizeof(WideBvhNode) + sizeof(TriangleBlock));
    SurfaceHit hit;
    EXPECT_TRUE(g.Intersect({Vec3(0.2f, 0.2f, 0), Vec3(0, 0, -1)}, hit));
    EXPECT_FALSE(g.Intersect({Vec3(0.8f, 0.8f, 0), Vec3(0, 0, -1)}, hit));
    const Bounds3 extent = g.BoundedExtent();
    EXPECT_EQ(extent.lower, Vec3(0, 0, -2));
    EXPECT_EQ(extent.upper, Vec3(1, 1, -2));
}

TEST(Bvh, ConcentricSpheresAndStackedTrianglesMatchBruteForce) {
    Geometry g;
    BruteForce reference;
    for (int i = 1; i <= 500; ++i) {
        g.AddSphere({1, 2, 3}, 0.01f * float(i), 0);
        reference.spheres.push_back({{1, 2, 3}, 0.01f * float(i)});
    }
    const std::array<Vec3, 3> tri{Vec3(-1, -1, -1), Vec3(8, -1, -1), Vec3(-1, 8, -1)};
    std::vector<Vec3> positions;
    std::vector<uint32_t> indices;
    for (uint32_t i = 0; i < 500; ++i) {
        positions.insert(positions.end(), tri.begin(), tri.end());
        indices.insert(indices.end(), {3 * i, 3 * i + 1, 3 * i + 2});
        reference.triangles.push_back(tri);
    }
    g.AddMesh(positions, {}, {}, indices, 0);
    g.Build();
    TestRandom random(51);
    for (int i = 0; i < 1000; ++i) {
        const Ray ray{random.InBox(-8, 8), random.UnitVector()};
        float t;
        uint32_t id = 0;
        const bool expected = reference.Intersect(ray, t, id);
        SurfaceHit hit;
        ASSERT_EQ(g.Intersect(ray, hit), expected);
        ASSERT_EQ(g.Occluded(ray), expected);
        if (!expected) continue;
        EXPECT_EQ(hit.t, t);
        // The stacked triangles tie; the spheres have distinct t.
        if (id < 500) {
            EXPECT_EQ(hit.primitive, id);
        }
    }
}

// Not run by default (it takes seconds): build time, memory and speed for a million triangles.
// Run with --gtest_also_run_disabled_tests --gtest_filter='*MillionTriangles*'.
TEST(Bvh, DISABLED_MillionTrianglesPerformance) {
    // A bumpy sphere of 500 x 1000 quads, two triangles each.
    constexpr int kRows = 500, kColumns = 1000;
    std::vector<Vec3> positions;
    for (int j = 0; j <= kRows; ++j) {
        for (int i = 0; i < kColumns; ++i) {
            const float theta = 3.14159265f * float(j) / kRows;
            const float phi = 2 * 3.14159265f * float(i) / kColumns;
            const float r = 1.0f + 0.05f * std::sin(23 * theta) * std::sin(17 * phi);
            positions.push_back(r * Vec3(std::sin(theta) * std::cos(phi), std::cos(theta),
                                         std::sin(theta) * std::sin(phi)));
        }
    }
    std::vector<uint32_t> indices;
    for (int j = 0; j < kRows; ++j) {
        for (int i = 0; i < kColumns; ++i) {
            const uint32_t a = uint32_t(j * kColumns + i);
            const uint32_t b = uint32_t(j * kColumns + (i + 1) % kColumns);
            const uint32_t c = a + kColumns, d = b + kColumns;
            indices.insert(indices.end(), {a, b, d, a, d, c});
        }
    }
    const size_t triangles = indices.size() / 3;
    Geometry g;
    g.AddMesh(std::move(positions), {}, {}, std::move(indices), 0);
    g.Build();
    const GeometryStats stats = g.Stats();
    std::printf("triangles %zu (in BVH %zu), nodes %zu, build %.3f s, %.1f bytes/primitive\n",
                triangles, stats.primitives, stats.bvhNodes, stats.buildSeconds,
                double(stats.bvhBytes) / double(stats.primitives));

    TestRandom random(61);
    constexpr int kRays = 2'000'000;
    std::vector<Ray> rays(kRays);
    for (Ray& ray : rays) {
        // Half from inside the bounds in random directions, half from outside at the sphere.
        if (&ray - rays.data() < kRays / 2) {
            ray = {random.InBox(-1.1f, 1.1f), random.UnitVector()};
        } else {
            const Vec3 origin = 4.0f * random.UnitVector();
            ray = {origin, glm::normalize(random.InBox(-0.8f, 0.8f) - origin)};
        }
    }
    uint64_t hits = 0;
    util::Stopwatch watch;
    for (const Ray& ray : rays) {
        SurfaceHit hit;
        hits += g.Intersect(ray, hit) ? 1 : 0;
    }
    const double intersectSeconds = watch.Seconds();
    watch.Restart();
    uint64_t occluded = 0;
    for (const Ray& ray : rays) occluded += g.Occluded(ray) ? 1 : 0;
    const double occludedSeconds = watch.Seconds();
    std::printf("Intersect: %.2f Mrays/s (%.1f%% hit); Occluded: %.2f Mrays/s\n",
                kRays / intersectSeconds * 1e-6, 100.0 * double(hits) / kRays,
                kRays / occludedSeconds * 1e-6);
    EXPECT_EQ(hits, occluded);

    // Coherent: a 1000 x 1000 pinhole camera at z = 3 in scanline order, as a tile renders.
    constexpr int kSide = 1000;
    watch.Restart();
    uint64_t cameraHits = 0;
    for (int y = 0; y < kSide; ++y) {
        for (int x = 0; x < kSide; ++x) {
            const Vec3 film((float(x) + 0.5f) / kSide - 0.5f, 0.5f - (float(y) + 0.5f) / kSide,
                            -1.0f);
            SurfaceHit hit;
            cameraHits += g.Intersect({Vec3(0, 0, 3), glm::normalize(film)}, hit) ? 1 : 0;
        }
    }
    const double cameraSeconds = watch.Seconds();
    std::printf("camera rays: %.2f Mrays/s (%.1f%% hit)\n", kSide * kSide / cameraSeconds * 1e-6,
                100.0 * double(cameraHits) / (kSide * kSide));
}

}  // namespace
}  // namespace rayfarm::render
