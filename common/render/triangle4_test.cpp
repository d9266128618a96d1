#include "common/render/triangle4.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "common/render/test_random.h"
#include "common/render/triangle.h"

namespace rayfarm::render {
namespace {

using test::TestRandom;

void SetLane(TriangleBlock& block, int lane, const Vec3& p0, const Vec3& p1, const Vec3& p2) {
    const Vec3 p[3] = {p0, p1, p2};
    for (int vertex = 0; vertex < 3; ++vertex) {
        for (int axis = 0; axis < 3; ++axis) block.p[vertex][axis][lane] = p[vertex][axis];
    }
}

// The 4-wide block test must find exactly what the scalar test finds looping over the same
// lanes in order, down to the bits of t and the barycentrics: that is what keeps images the
// same bytes. Rays aimed at vertices and edge midpoints of triangles on a coarse integer grid
// make edge functions exactly zero (the double-precision path), axis-aligned directions make
// the shear trivial, and blocks with two triangles at the same place make ties in t, where
// lane order decides.
TEST(Triangle4, FindsWhatTheScalarLoopFinds) {
    TestRandom random(4);
    int hits = 0, zeroEdgeHits = 0, rounds = 0;
    for (int round = 0; round < 20000; ++round) {
        TriangleBlock block{};
        const bool onGrid = round % 2 == 0;
        Vec3 corners[4][3];
        for (auto& triangle : corners) {
            for (Vec3& p : triangle) {
                p = onGrid ? glm::floor(random.InBox(-3, 3)) : random.InBox(-1, 1);
            }
        }
        if (round % 11 == 0) {
            for (int k = 0; k < 3; ++k) corners[3][k] = corners[round % 3][k];
        }
        for (int lane = 0; lane < 4; ++lane) {
            SetLane(block, lane, corners[lane][0], corners[lane][1], corners[lane][2]);
        }
        const Vec3 origin = onGrid ? glm::floor(random.InBox(-4, 4)) : random.InBox(-2, 2);
        const Vec3& aim = corners[round % 4][round % 3];
        const Vec3& other = corners[round % 4][(round + 1) % 3];
        Vec3 target = round % 3 == 0   ? aim
                      : round % 3 == 1 ? 0.5f * (aim + other)
                                       : random.InBox(-1, 1);
        Vec3 direction = target - origin;
        if (round % 7 == 0) direction = Vec3(0, 0, round % 2 ? 1.0f : -1.0f);
        if (glm::dot(direction, direction) == 0.0f) continue;
        const Ray ray{origin, direction};
        const TriangleRay scalarRay(ray);
        const TriangleRay4 blockRay(ray);
        const float tMax = round % 5 == 0 ? kInfinity : random.Uniform(0.1f, 3.0f);
        const int lanes = 1 + round % 4;

        float scalarT = tMax;
        TriangleHit scalarHit;
        int scalarLane = -1;
        for (int lane = 0; lane < lanes; ++lane) {
            if (IntersectTriangle(scalarRay, block.Vertex(0, lane), block.Vertex(1, lane),
                                  block.Vertex(2, lane), scalarT, scalarHit)) {
                scalarT = scalarHit.t;
                scalarLane = lane;
            }
        }
        float blockT = tMax;
        TriangleHit blockHit;
        const int blockLane = IntersectTriangleBlock(blockRay, block, lanes, blockT, blockHit);
        ++rounds;
        ASSERT_EQ(blockLane, scalarLane) << "round " << round;
        ASSERT_EQ(OccludingTriangleLane(blockRay, block, lanes, tMax) >= 0, scalarLane >= 0)
            << "round " << round;
        if (scalarLane < 0) continue;
        ++hits;
        EXPECT_EQ(blockT, scalarT);
        EXPECT_EQ(blockHit.t, scalarHit.t);
        EXPECT_EQ(blockHit.b0, scalarHit.b0);
        EXPECT_EQ(blockHit.b1, scalarHit.b1);
        EXPECT_EQ(blockHit.b2, scalarHit.b2);
        if (scalarHit.b0 == 0.0f || scalarHit.b1 == 0.0f || scalarHit.b2 == 0.0f) ++zeroEdgeHits;
    }
    // Enough hits, and enough of them through an edge or vertex, to mean something.
    EXPECT_GT(hits, rounds / 10);
    EXPECT_GT(zeroEdgeHits, 100);
}

// A lane the 4-wide values reject must be one the scalar test rejects, for any tMax: a block
// test may skip it. Dropping the zero-edge lanes would fail FindsWhatTheScalarLoopFinds. And
// the evaluation does filter: off any vertex or edge, it keeps a lane the scalar test misses
// only when the final division rounds onto a bound, which random rays all but never meet
// (keeping every lane would still be exact, only slower, so this is what catches that).
TEST(Triangle4, CandidatesIncludeEveryScalarHitAndLittleElse) {
    TestRandom random(9);
    int hits = 0, keptMisses = 0;
    for (int round = 0; round < 5000; ++round) {
        TriangleBlock block{};
        for (int lane = 0; lane < 4; ++lane) {
            SetLane(block, lane, random.InBox(-1, 1), random.InBox(-1, 1), random.InBox(-1, 1));
        }
        const Ray ray{random.InBox(-2, 2), random.InBox(-1, 1)};
        if (glm::dot(ray.direction, ray.direction) == 0.0f) continue;
        const TriangleRay4 blockRay(ray);
        const float tMax = random.Uniform(0.1f, 4.0f);
        TriangleLanes values;
        const uint32_t kept = EvaluateTriangleBlock(blockRay, block, 4, tMax, values);
        for (int lane = 0; lane < 4; ++lane) {
            TriangleHit hit;
            const bool keep = (kept >> lane) & 1u;
            if (IntersectTriangle(blockRay.ray, block.Vertex(0, lane), block.Vertex(1, lane),
                                  block.Vertex(2, lane), tMax, hit)) {
                ++hits;
                ASSERT_TRUE(keep) << "round " << round << " lane " << lane;
            } else if (keep) {
                ++keptMisses;
            }
        }
    }
    EXPECT_GT(hits, 100);
    EXPECT_LT(keptMisses, 10);
}

}  // namespace
}  // namespace rayfarm::render
