#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/geometry/constants.h"
#include "common/render/geometry.h"
#include "common/util/rng.h"

namespace rayfarm::render {
namespace {

// A uniform direction from two uniforms (z uniform in [-1, 1]).
Vec3 Direction(const util::Uniform2& u) {
    const float z = 1 - 2 * u.u;
    const float r = std::sqrt(std::max(0.0f, 1 - z * z));
    const float phi = kTwoPi * u.v;
    return {r * std::cos(phi), r * std::sin(phi), z};
}

// Every kind of shape in one world, so that primitive ids of all kinds are exercised.
Geometry MixedWorld() {
    Geometry g;
    for (int i = 0; i < 40; ++i) {
        const util::Uniform2 a = util::ToUniform2(util::Mix64(uint64_t(i) * 3 + 1));
        const util::Uniform2 b = util::ToUniform2(util::Mix64(uint64_t(i) * 3 + 2));
        g.AddSphere(Vec3(4 * a.u - 2, 4 * a.v - 2, 4 * b.u - 2), 0.1f + 0.3f * b.v, 1);
    }
    std::vector<Vec3> positions;
    std::vector<uint32_t> indices;
    for (int i = 0; i < 60; ++i) {
        const util::Uniform2 a = util::ToUniform2(util::Mix64(uint64_t(i) * 5 + 1000));
        const util::Uniform2 b = util::ToUniform2(util::Mix64(uint64_t(i) * 5 + 1001));
        const Vec3 p(4 * a.u - 2, 4 * a.v - 2, 4 * b.u - 2);
        const auto base = uint32_t(positions.size());
        positions.insert(positions.end(), {p, p + Vec3(0.5f, 0, b.v), p + Vec3(0, 0.5f, 0.2f)});
        indices.insert(indices.end(), {base, base + 1, base + 2});
    }
    g.AddMesh(positions, {}, {}, indices, 2);
    g.AddCone(Vec3(0, -1, 0), 0.5f, Vec3(0, 1, 0), 0.2f, 3);
    g.AddCone(Vec3(1, 1, 1), 0.3f, Vec3(1.5f, 2, 1), 0.3f, 3);
    g.AddPlane(Vec3(0, -3, 0), Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, 0, 1), 4);
    g.Build();
    return g;
}

TEST(GeometryKernel, IntersectPrimitiveAgreesWithIntersect) {
    const Geometry g = MixedWorld();
    int hits = 0;
    int kinds[4] = {};  // spheres, triangles, cones, planes by id range
    for (uint32_t i = 0; i < 20000; ++i) {
        const Vec3 origin = 5.0f * Direction(util::ToUniform2(util::Mix64(2 * uint64_t(i))));
        const Vec3 toward = 2.0f * Direction(util::ToUniform2(util::Mix64(2 * uint64_t(i) + 1)));
        const Ray ray{origin, glm::normalize(toward - origin), i % 3 == 0 ? 6.0f : kInfinity};
        SurfaceHit hit;
        float t = -1;
        uint32_t primitive = 12345;
        const bool full = g.Intersect(ray, hit);
        ASSERT_EQ(g.IntersectPrimitive(ray, t, primitive), full) << "ray " << i;
        ASSERT_EQ(g.Occluded(ray), full) << "ray " << i;
        if (!full) continue;
        ++hits;
        EXPECT_EQ(t, hit.t);
        EXPECT_EQ(primitive, hit.primitive);
        kinds[primitive < 40 ? 0 : primitive < 100 ? 1 : primitive < 102 ? 2 : 3]++;
    }
    EXPECT_GT(hits, 1000);
    for (const int k : kinds) EXPECT_GT(k, 0);
}

}  // namespace
}  // namespace rayfarm::render
