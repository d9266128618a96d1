#include "common/render/sphere4.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/render/sphere.h"
#include "common/render/test_random.h"

namespace rayfarm::render {
namespace {

using test::TestRandom;

void SetLane(SphereBlock& block, int lane, const SphereShape& s) {
    for (int axis = 0; axis < 3; ++axis) block.center[axis][lane] = s.center[axis];
    block.radius[lane] = s.radius;
}

// The 4-wide block test must find exactly the scalar loop's hit in lane order, down to the
// bits of t: that is what keeps images the same bytes. The rounds mix rays from outside and
// from inside spheres, rays aimed at a sphere's centre or grazing its rim, unnormalised and
// negative directions, scales from 1e-3 to 1e4, spheres sharing a centre (ties in t, where
// lane order decides) and tMax values that cut between the two roots.
TEST(Sphere4, FindsWhatTheScalarLoopFinds) {
    TestRandom random(11);
    int hits = 0, insideHits = 0, rounds = 0;
    for (int round = 0; round < 40000; ++round) {
        const float scale = std::pow(10.0f, float(round % 8) - 3.0f);
        SphereBlock block{};
        SphereShape shapes[4];
        for (int lane = 0; lane < 4; ++lane) {
            shapes[lane] = {random.InBox(-1, 1) * scale, random.Uniform(0.05f, 0.6f) * scale};
        }
        if (round % 9 == 0) shapes[2] = {shapes[0].center, shapes[0].radius};
        for (int lane = 0; lane < 4; ++lane) SetLane(block, lane, shapes[lane]);
        const SphereShape& aim = shapes[round % 4];
        Vec3 origin = random.InBox(-3, 3) * scale;
        if (round % 5 == 0) origin = aim.center + 0.5f * aim.radius * random.UnitVector();
        Vec3 direction;
        switch (round % 3) {
            case 0:
                direction = aim.center - origin;
                break;  // through the centre
            case 1: {   // close to the rim
                const Vec3 toCenter = aim.center - origin;
                Vec3 side = glm::cross(toCenter, random.UnitVector());
                const float sideLength = glm::length(side);
                if (!(sideLength > 0.0f)) continue;
                side *= aim.radius * random.Uniform(0.98f, 1.02f) / sideLength;
                direction = toCenter + side;
                break;
            }
            default:
                direction = random.InBox(-1, 1) * random.Uniform(0.1f, 10.0f);
        }
        if (!(glm::dot(direction, direction) > 0.0f)) continue;
        const Ray ray{origin, direction};
        const SphereRay4 blockRay(ray);
        const float tMax = round % 4 == 0 ? kInfinity : random.Uniform(0.05f, 3.0f);
        const int lanes = 1 + round % 4;

        float scalarT = tMax;
        int scalarLane = -1;
        for (int lane = 0; lane < lanes; ++lane) {
            float t;
            if (IntersectSphere(block.Shape(lane), origin, direction, scalarT, t)) {
                scalarT = t;
                scalarLane = lane;
            }
        }
        float blockT = tMax;
        const int blockLane = IntersectSphereBlock(blockRay, block, lanes, blockT);
        ++rounds;
        ASSERT_EQ(blockLane, scalarLane) << "round " << round;
        ASSERT_EQ(OccludingSphereLane(blockRay, block, lanes, tMax) >= 0, scalarLane >= 0)
            << "round " << round;
        ASSERT_EQ(blockT, scalarT) << "round " << round;
        if (scalarLane < 0) continue;
        ++hits;
        if (glm::length(origin - shapes[scalarLane].center) < shapes[scalarLane].radius) {
            ++insideHits;
        }
    }
    EXPECT_GT(hits, rounds / 4);
    EXPECT_GT(insideHits, 1000);
}

// Lanes past `lanes` are never reported, whatever they hold: a leaf's last block is partly
// filled and its unused lanes are zeros, which a ray through the origin would otherwise hit.
TEST(Sphere4, IgnoresLanesPastTheCount) {
    SphereBlock block{};
    SetLane(block, 0, {Vec3(5, 0, 0), 1.0f});
    SetLane(block, 1, {Vec3(0, 0, 0), 1.0f});  // on the ray, but past the count
    const Ray ray{Vec3(0, 0, -10), Vec3(0, 0, 1)};
    const SphereRay4 blockRay(ray);
    float t = kInfinity;
    EXPECT_EQ(IntersectSphereBlock(blockRay, block, 1, t), -1);
    EXPECT_EQ(OccludingSphereLane(blockRay, block, 1, kInfinity), -1);
    EXPECT_EQ(IntersectSphereBlock(blockRay, block, 2, t), 1);
    EXPECT_EQ(t, 9.0f);
}

}  // namespace
}  // namespace rayfarm::render
