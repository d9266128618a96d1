#include "common/render/geometry.h"
#include "common/render/test_random.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <vector>

#include "common/geometry/constants.h"
#include "common/render/sphere.h"
#include "common/util/rng.h"

namespace rayfarm::render {
namespace {

Ray MakeRay(Vec3 origin, Vec3 direction, float tMax = kInfinity) {
    return {origin, glm::normalize(direction), tMax};
}

bool IsFinite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

using test::TestRandom;

// The hit a ray must produce, and whether Occluded agrees with it.
void ExpectConsistent(const Geometry& g, const Ray& ray) {
    SurfaceHit hit;
    const bool any = g.Intersect(ray, hit);
    EXPECT_EQ(any, g.Occluded(ray));
    if (any) {
        EXPECT_TRUE(std::isfinite(hit.t));
        EXPECT_TRUE(IsFinite(hit.position));
        EXPECT_TRUE(IsFinite(hit.geometricNormal));
        EXPECT_TRUE(IsFinite(hit.shadingNormal));
    }
}

TEST(Sphere, HitFromOutsideHasOutwardNormalAndUv) {
    Geometry g;
    g.AddSphere({0, 0, -5}, 1, 7);
    g.Build();
    SurfaceHit hit;
    ASSERT_TRUE(g.Intersect(MakeRay({0, 0, 0}, {0, 0, -1}), hit));
    EXPECT_FLOAT_EQ(hit.t, 4.0f);
    EXPECT_FLOAT_EQ(hit.position.z, -4.0f);
    EXPECT_FLOAT_EQ(hit.geometricNormal.z, 1.0f);
    EXPECT_EQ(hit.shadingNormal, hit.geometricNormal);
    EXPECT_EQ(hit.material, 7u);
    EXPECT_EQ(hit.primitive, 0u);
    // Normal +z: longitude atan2(1, 0) = pi/2 -> u = 1/4; on the equator v = 1/2.
    EXPECT_NEAR(hit.uv.x, 0.25f, 1e-6f);
    EXPECT_NEAR(hit.uv.y, 0.5f, 1e-6f);

    ASSERT_TRUE(g.Intersect(MakeRay({0, 10, -5}, {0, -1, 0}), hit));
    EXPECT_NEAR(hit.uv.y, 0.0f, 1e-6f);  // the top is v = 0
    ASSERT_TRUE(g.Intersect(MakeRay({0, -10, -5}, {0, 1, 0}), hit));
    EXPECT_NEAR(hit.uv.y, 1.0f, 1e-6f);
    ASSERT_TRUE(g.Intersect(MakeRay({-10, 0, -5.0f}, {1, 0, 0}), hit));
    EXPECT_GE(hit.uv.x, 0.0f);
    EXPECT_LT(hit.uv.x, 1.0f);
}

TEST(Sphere, MissesBesideAndBehind) {
    Geometry g;
    g.AddSphere({0, 0, -5}, 1, 0);
    g.Build();
    SurfaceHit hit;
    EXPECT_FALSE(g.Intersect(MakeRay({1.01f, 0, 0}, {0, 0, -1}), hit));
    EXPECT_FALSE(g.Intersect(MakeRay({0, 0, 0}, {0, 0, 1}), hit));  // sphere behind
    EXPECT_FALSE(g.Occluded(MakeRay({0, 0, 0}, {0, 0, 1})));
}

TEST(Sphere, TangentRaysGiveNoNanAndAgree) {
    Geometry g;
    g.AddSphere({0, 0, -5}, 1, 0);
    g.Build();
    // Sweep x through the silhouette at x = 1 in ulp-sized and larger steps.
    float x = 1.0f;
    for (int i = 0; i < 64; ++i) x = std::nextafter(x, 0.0f);
    for (int i = 0; i < 128; ++i, x = std::nextafter(x, 2.0f)) {
        ExpectConsistent(g, MakeRay({x, 0, 0}, {0, 0, -1}));
    }
    SurfaceHit hit;
    EXPECT_TRUE(g.Intersect(MakeRay({0.999f, 0, 0}, {0, 0, -1}), hit));
    EXPECT_FALSE(g.Intersect(MakeRay({1.001f, 0, 0}, {0, 0, -1}), hit));
    // The same ray always gives the same answer.
    const Ray tangent = MakeRay({1, 0, 0}, {0, 0, -1});
    SurfaceHit first;
    const bool firstAny = g.Intersect(tangent, first);
    for (int i = 0; i < 4; ++i) {
        SurfaceHit again;
        ASSERT_EQ(g.Intersect(tangent, again), firstAny);
        if (firstAny) {
            EXPECT_EQ(again.t, first.t);
        }
    }
}

TEST(Sphere, RayFromInsideHitsTheFarSide) {
    Geometry g;
    g.AddSphere({1, 2, 3}, 2, 0);
    g.Build();
    SurfaceHit hit;
    ASSERT_TRUE(g.Intersect(MakeRay({1, 2, 3}, {0, 1, 0}), hit));
    EXPECT_FLOAT_EQ(hit.t, 2.0f);
    EXPECT_NEAR(hit.geometricNormal.y, 1.0f, 1e-6f);  // outward, not facing the ray
    ASSERT_TRUE(g.Intersect(MakeRay({1.5f, 2, 3}, {-1, 0, 0}), hit));
    EXPECT_FLOAT_EQ(hit.t, 2.5f);
    EXPECT_NEAR(hit.geometricNormal.x, -1.0f, 1e-6f);
}

TEST(Sphere, FarFromOriginAndExtremeRadii) {
    {
        // Far away: the hit is re-projected onto the sphere.
        const Vec3 c(1e5f, 2e5f, -3e5f);
        const float r = 10;
        Geometry g;
        g.AddSphere(c, r, 0);
        g.Build();
        SurfaceHit hit;
        ASSERT_TRUE(g.Intersect(MakeRay({0, 0, 0}, c), hit));
        const double distance = glm::length(Vec3d(c));
        EXPECT_NEAR(hit.t, distance - r, distance * 1e-6);
        const double onSurface = glm::length(Vec3d(hit.position) - Vec3d(c));
        EXPECT_NEAR(onSurface, r, 0.05);  // a few ulps of 3e5
    }
    {
        Geometry g;
        g.AddSphere({0, 0, -1}, 1e-4f, 0);
        g.Build();
        SurfaceHit hit;
        ASSERT_TRUE(g.Intersect(MakeRay({0, 0, 0}, {0, 0, -1}), hit));
        EXPECT_NEAR(hit.t, 1.0 - 1e-4, 1e-7);
        EXPECT_NEAR(hit.geometricNormal.z, 1.0f, 1e-4f);
        EXPECT_FALSE(g.Intersect(MakeRay({2e-4f, 0, 0}, {0, 0, -1}), hit));
    }
    {
        Geometry g;
        g.AddSphere({0, 0, -1e5f - 10}, 1e5f, 0);
        g.Build();
        SurfaceHit hit;
        ASSERT_TRUE(g.Intersect(MakeRay({0, 0, 0}, {0, 0, -1}), hit));
        EXPECT_NEAR(hit.t, 10.0f, 0.02f);  // the distances themselves have ulps of 0.008
    }
}

TEST(Plane, HitWithUvAndNormal) {
    Geometry g;
    g.AddSphere({100, 100, 100}, 1, 0);
    g.AddPlane({0, -1, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, 3);
    g.Build();
    SurfaceHit hit;
    ASSERT_TRUE(g.Intersect(MakeRay({0, 0, 0}, {1, -1, 0}), hit));
    EXPECT_FLOAT_EQ(hit.t, std::sqrt(2.0f));
    EXPECT_FLOAT_EQ(hit.position.y, -1.0f);
    EXPECT_NEAR(hit.uv.x, 1.0f, 1e-6f);
    EXPECT_NEAR(hit.uv.y, 0.0f, 1e-6f);
    EXPECT_EQ(hit.geometricNormal, Vec3(0, 1, 0));
    EXPECT_EQ(hit.material, 3u);
    EXPECT_EQ(hit.primitive, 1u);  // after the one bounded primitive
}

TEST(Plane, ParallelRaysMissWithoutNan) {
    Geometry g;
    g.AddPlane({0, -1, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, 0);
    g.Build();
    SurfaceHit hit;
    EXPECT_FALSE(g.Intersect(MakeRay({0, 0, 0}, {1, 0, 0}), hit));
    EXPECT_FALSE(g.Intersect(MakeRay({0, -1, 0}, {0, 0, 1}), hit));  // lying in the plane
    EXPECT_FALSE(g.Occluded(MakeRay({0, -1, 0}, {0, 0, 1})));
    EXPECT_FALSE(g.Intersect(MakeRay({0, 0, 0}, {0, 1, 0}), hit));  // pointing away
}

TEST(Plane, HitFromBehindKeepsItsOwnNormal) {
    Geometry g;
    g.AddPlane({0, -1, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, 0);
    g.Build();
    SurfaceHit hit;
    ASSERT_TRUE(g.Intersect(MakeRay({2, -3, 0}, {0, 1, 0}), hit));
    EXPECT_FLOAT_EQ(hit.t, 2.0f);
    EXPECT_EQ(hit.geometricNormal, Vec3(0, 1, 0));
    EXPECT_NEAR(hit.uv.x, 2.0f, 1e-6f);
}

Geometry OneTriangle() {
    Geometry g;
    g.AddMesh({{0, 0, -2}, {1, 0, -2}, {0, 1, -2}}, {}, {}, {0, 1, 2}, 5);
    g.Build();
    return g;
}

TEST(Triangle, HitHasTBarycentricUvAndWindingNormal) {
    const Geometry g = OneTriangle();
    SurfaceHit hit;
    ASSERT_TRUE(g.Intersect(MakeRay({0.25f, 0.5f, 0}, {0, 0, -1}), hit));
    EXPECT_FLOAT_EQ(hit.t, 2.0f);
    // uv = (b1, b2): the weights of the second and third vertex.
    EXPECT_FLOAT_EQ(hit.uv.x, 0.25f);
    EXPECT_FLOAT_EQ(hit.uv.y, 0.5f);
    EXPECT_FLOAT_EQ(hit.position.x, 0.25f);
    EXPECT_FLOAT_EQ(hit.position.y, 0.5f);
    EXPECT_FLOAT_EQ(hit.position.z, -2.0f);
    EXPECT_EQ(hit.geometricNormal, Vec3(0, 0, 1));
    EXPECT_EQ(hit.shadingNormal, Vec3(0, 0, 1));
    EXPECT_EQ(hit.material, 5u);
    EXPECT_EQ(hit.primitive, 0u);
    // From behind: the same surface, the winding normal unchanged.
    ASSERT_TRUE(g.Intersect(MakeRay({0.25f, 0.5f, -4}, {0, 0, 1}), hit));
    EXPECT_FLOAT_EQ(hit.t, 2.0f);
    EXPECT_EQ(hit.geometricNormal, Vec3(0, 0, 1));
}

TEST(Triangle, MissesJustOutsideEdges) {
    const Geometry g = OneTriangle();
    SurfaceHit hit;
    EXPECT_FALSE(g.Intersect(MakeRay({-1e-6f, 0.5f, 0}, {0, 0, -1}), hit));
    EXPECT_FALSE(g.Intersect(MakeRay({0.5f, -1e-6f, 0}, {0, 0, -1}), hit));
    EXPECT_FALSE(g.Intersect(MakeRay({0.5f + 1e-6f, 0.5f + 1e-6f, 0}, {0, 0, -1}), hit));
    EXPECT_TRUE(g.Intersect(MakeRay({1e-6f, 0.5f, 0}, {0, 0, -1}), hit));
    EXPECT_TRUE(g.Intersect(MakeRay({0.5f - 1e-6f, 0.5f - 1e-6f, 0}, {0, 0, -1}), hit));
}

TEST(Triangle, DegenerateTrianglesNeverHitAndKeepIdsStable) {
    Geometry g;
    g.AddMesh({{0, 0, -2}, {1, 0, -2}, {2, 0, -2}, {0, 1, -2}, {5, 5, 5}}, {}, {},
              {0, 1, 2, /* collinear */
               0, 0, 3, /* repeated vertex */
               4, 4, 4, /* a point */
               0, 1, 3},
              0);
    g.Build();
    TestRandom random(1);
    for (int i = 0; i < 2000; ++i) {
        const Vec3 target = i % 2 ? Vec3(random.Uniform(0, 2), 0, -2) : Vec3(5, 5, 5);
        const Vec3 origin = target + 3.0f * random.UnitVector();
        const Ray ray = MakeRay(origin, target - origin);
        SurfaceHit hit;
        if (g.Intersect(ray, hit)) {
            EXPECT_EQ(hit.primitive, 3u);  // only the proper triangle, fourth in the mesh
            EXPECT_TRUE(IsFinite(hit.position));
        }
    }
    // Along the degenerate triangle's own line.
    SurfaceHit hit;
    EXPECT_FALSE(g.Intersect(MakeRay({-1, 0, -2}, {1, 0, 0}), hit));
    ASSERT_TRUE(g.Intersect(MakeRay({0.25f, 0.25f, 0}, {0, 0, -1}), hit));
    EXPECT_EQ(hit.primitive, 3u);
}

TEST(Triangle, ShadingNormalsAndUvsInterpolate) {
    Geometry g;
    const Vec3 tilted = glm::normalize(Vec3(1, 0, 1));
    g.AddMesh({{0, 0, -2},
               {1, 0, -2},
               {0, 1, -2},
               {0, 0, -3},
               {1, 0, -3},
               {0, 1, -3},
               {0, 0, -4},
               {1, 0, -4},
               {0, 1, -4}},
              {{0, 0, 1},
               tilted,
               {0, 0, 1},  // smooth
               {0, 0, -1},
               {0, 0, -1},
               {0, 0, -1},  // opposite to the winding: flipped
               {0, 0, 0},
               {1, 0, 0},
               {-1, 0, 0}},  // cancel out: geometric normal
              {{0, 0}, {2, 0}, {0, 4}, {}, {}, {}, {}, {}, {}}, {0, 1, 2, 3, 4, 5, 6, 7, 8}, 0);
    g.Build();
    SurfaceHit hit;
    ASSERT_TRUE(g.Intersect(MakeRay({0.5f, 0.25f, 0}, {0, 0, -1}), hit));
    EXPECT_EQ(hit.primitive, 0u);
    const Vec3 expected =
        glm::normalize(0.25f * Vec3(0, 0, 1) + 0.5f * tilted + 0.25f * Vec3(0, 0, 1));
    EXPECT_NEAR(hit.shadingNormal.x, expected.x, 1e-6f);
    EXPECT_NEAR(hit.shadingNormal.z, expected.z, 1e-6f);
    EXPECT_NEAR(hit.uv.x, 1.0f, 1e-6f);
    EXPECT_NEAR(hit.uv.y, 1.0f, 1e-6f);

    ASSERT_TRUE(g.Intersect(MakeRay({0.2f, 0.2f, -2.5f}, {0, 0, -1}), hit));
    EXPECT_EQ(hit.primitive, 1u);
    EXPECT_EQ(hit.shadingNormal, Vec3(0, 0, 1));

    ASSERT_TRUE(g.Intersect(MakeRay({0.25f, 0.25f, -3.5f}, {0, 0, -1}), hit));
    EXPECT_EQ(hit.primitive, 2u);
    EXPECT_EQ(hit.shadingNormal, hit.geometricNormal);
}

// A cube [-1, 1]^3 with every face split into n x n quads of two triangles, all sharing
// vertices: a closed mesh. Vertex coordinates are exact in float.
Geometry SubdividedCube(int n) {
    std::vector<Vec3> positions;
    std::vector<uint32_t> indices;
    for (int axis = 0; axis < 3; ++axis) {
        for (const float side : {-1.0f, 1.0f}) {
            const uint32_t first = uint32_t(positions.size());
            for (int j = 0; j <= n; ++j) {
                for (int i = 0; i <= n; ++i) {
                    Vec3 p;
                    p[axis] = side;
                    p[(axis + 1) % 3] = -1.0f + 2.0f * float(i) / float(n);
                    p[(axis + 2) % 3] = -1.0f + 2.0f * float(j) / float(n);
                    positions.push_back(p);
                }
            }
            // Neighbouring faces must share vertices: merge by position below.
            for (int j = 0; j < n; ++j) {
                for (int i = 0; i < n; ++i) {
                    const uint32_t a = first + uint32_t(j * (n + 1) + i);
                    const uint32_t b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
                    indices.insert(indices.end(), {a, b, d, a, d, c});
                }
            }
        }
    }
    // Weld duplicates so that the faces' borders are the same vertices.
    std::vector<Vec3> welded;
    std::vector<uint32_t> remap(positions.size());
    for (size_t i = 0; i < positions.size(); ++i) {
        size_t k = 0;
        while (k < welded.size() && welded[k] != positions[i]) ++k;
        if (k == welded.size()) welded.push_back(positions[i]);
        remap[i] = uint32_t(k);
    }
    for (uint32_t& index : indices) index = remap[index];
    Geometry g;
    g.AddMesh(std::move(welded), {}, {}, std::move(indices), 0);
    g.Build();
    return g;
}

TEST(Triangle, WatertightAtSharedEdgesAndVerticesOfAClosedMesh) {
    constexpr int kN = 8;
    const Geometry cube = SubdividedCube(kN);
    ASSERT_EQ(cube.Stats().primitives, size_t(6 * kN * kN * 2));
    TestRandom random(2);
    int rays = 0;
    for (int i = 0; i < 4000; ++i) {
        // A grid vertex, or the middle of a grid edge or of a quad's diagonal, on some face.
        Vec3 target;
        const int axis = i % 3;
        target[axis] = (i / 3) % 2 ? 1.0f : -1.0f;
        const int kind = (i / 6) % 4;
        const float step = 2.0f / kN;
        const float gi = float(int(random.Uniform() * (kN + 1))) * step - 1.0f;
        const float gj = float(int(random.Uniform() * (kN + 1))) * step - 1.0f;
        const float half = step * 0.5f;
        target[(axis + 1) % 3] = std::min(gi + (kind == 1 || kind == 3 ? half : 0.0f), 1.0f);
        target[(axis + 2) % 3] = std::min(gj + (kind == 2 || kind == 3 ? half : 0.0f), 1.0f);
        // From inside (every ray must hit) and from outside towards the point.
        const Vec3 inside = i % 4 == 0 ? Vec3(0.0f) : random.InBox(-0.9f, 0.9f);
        Ray ray = MakeRay(inside, target - inside);
        SurfaceHit hit;
        ASSERT_TRUE(cube.Intersect(ray, hit))
            << "leak from " << inside.x << " " << inside.y << " " << inside.z << " towards "
            << target.x << " " << target.y << " " << target.z;
        EXPECT_TRUE(cube.Occluded(ray));
        // From outside through the point to the inside one: the ray has to cross the surface,
        // near the point (whose own ulps the direction only approximates).
        const Vec3 outside = target + 2.0f * glm::normalize(target - inside);
        ray = MakeRay(outside, inside - outside);
        ASSERT_TRUE(cube.Intersect(ray, hit));
        EXPECT_LT(glm::length(hit.position - target), 1e-5f);
        rays += 2;
    }
    EXPECT_GT(rays, 4000);
}

TEST(Triangle, WatertightOctahedronFromItsCentre) {
    Geometry g;
    g.AddMesh({{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}}, {}, {},
              {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5}, 0);
    g.Build();
    // Straight at the six vertices and the twelve edge midpoints, and along every edge.
    const Vec3 vertices[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    int checked = 0;
    for (const Vec3& a : vertices) {
        for (const Vec3& b : vertices) {
            if (glm::dot(a, b) != 0.0f) continue;  // opposite or the same vertex
            for (int k = 0; k <= 64; ++k) {
                const float s = float(k) / 64.0f;
                const Vec3 onEdge = (1.0f - s) * a + s * b;
                SurfaceHit hit;
                ASSERT_TRUE(g.Intersect(MakeRay({0, 0, 0}, onEdge), hit)) << s;
                ++checked;
            }
        }
    }
    EXPECT_EQ(checked, 24 * 65);
}

TEST(Cone, CylinderHitsWithTAndNormal) {
    Geometry g;
    g.AddCone({0, 0, -5}, 1, {0, 2, -5}, 1, 9);
    g.Build();
    SurfaceHit hit;
    ASSERT_TRUE(g.Intersect(MakeRay({0, 1, 0}, {0, 0, -1}), hit));
    EXPECT_FLOAT_EQ(hit.t, 4.0f);
    EXPECT_NEAR(hit.geometricNormal.z, 1.0f, 1e-6f);
    EXPECT_NEAR(hit.uv.y, 0.5f, 1e-6f);
    EXPECT_EQ(hit.material, 9u);
    // From inside: the far wall, normal still outward.
    ASSERT_TRUE(g.Intersect(MakeRay({0, 1, -5}, {1, 0, 0}), hit));
    EXPECT_FLOAT_EQ(hit.t, 1.0f);
    EXPECT_NEAR(hit.geometricNormal.x, 1.0f, 1e-6f);
    // Open ends: above, below, and along the axis.
    EXPECT_FALSE(g.Intersect(MakeRay({0, 2.1f, 0}, {0, 0, -1}), hit));
    EXPECT_FALSE(g.Intersect(MakeRay({0, -0.1f, 0}, {0, 0, -1}), hit));
    EXPECT_FALSE(g.Intersect(MakeRay({0, 5, -5}, {0, -1, 0}), hit));
    EXPECT_FALSE(g.Intersect(MakeRay({0.5f, 5, -5}, {0, -1, 0}), hit));  // parallel to the side
    // Through the top opening at a slant: the inside of the wall.
    ASSERT_TRUE(g.Intersect(MakeRay({0, 3, -5}, {1, -1, 0}), hit));
    EXPECT_NEAR(hit.t, std::sqrt(2.0f), 1e-6f);
    EXPECT_NEAR(hit.position.y, 2.0f, 1e-6f);
}

TEST(Cone, TrueConeWithZeroApexRadius) {
    Geometry g;
    g.AddCone({0, 0, -5}, 1, {0, 2, -5}, 0, 0);
    g.Build();
    SurfaceHit hit;
    // At height 1 the radius is 1/2.
    ASSERT_TRUE(g.Intersect(MakeRay({0, 1, 0}, {0, 0, -1}), hit));
    EXPECT_FLOAT_EQ(hit.t, 4.5f);
    const Vec3 expected = glm::normalize(Vec3(0, 0.5f, 1));  // tilted up by the slope
    EXPECT_NEAR(hit.geometricNormal.y, expected.y, 1e-6f);
    EXPECT_NEAR(hit.geometricNormal.z, expected.z, 1e-6f);
    // Straight down, 0.2 from the axis: the radius is 0.2 at height 1.6.
    ASSERT_TRUE(g.Intersect(MakeRay({0, 5, -4.8f}, {0, -1, 0}), hit));
    EXPECT_NEAR(hit.t, 3.4f, 1e-5f);
    // Above the apex: nothing, not the mirrored nappe of the quadric.
    EXPECT_FALSE(g.Intersect(MakeRay({0, 2.5f, 0}, {0, 0, -1}), hit));
    EXPECT_FALSE(g.Intersect(MakeRay({0, 3, 0}, {0, 0, -1}), hit));
    // A truncated cone, radius 2 at the base and 1 at the top: 1.5 half way.
    Geometry truncated;
    truncated.AddCone({0, 0, -5}, 2, {0, 2, -5}, 1, 0);
    truncated.Build();
    ASSERT_TRUE(truncated.Intersect(MakeRay({0, 1, 0}, {0, 0, -1}), hit));
    EXPECT_FLOAT_EQ(hit.t, 3.5f);
}

TEST(Cone, BoundsAreTightForATiltedCone) {
    const Vec3 base(1, 2, 3), apex(2, 4, 1);
    const float r0 = 0.5f, r1 = 1.5f;
    Geometry g;
    g.AddCone(base, r0, apex, r1, 0);
    g.Build();
    const Bounds3 b = g.BoundedExtent();
    // The extent of many points on the two circles, against the computed box.
    const Vec3 w = glm::normalize(apex - base);
    const Vec3 u = glm::normalize(glm::cross(w, Vec3(0, 0, 1)));
    const Vec3 v = glm::cross(w, u);
    Bounds3 sampled;
    for (int i = 0; i < 4096; ++i) {
        const float angle = kTwoPi * float(i) / 4096.0f;
        const Vec3 around = std::cos(angle) * u + std::sin(angle) * v;
        sampled.Extend(base + r0 * around);
        sampled.Extend(apex + r1 * around);
    }
    for (int axis = 0; axis < 3; ++axis) {
        EXPECT_LE(b.lower[axis], sampled.lower[axis]);
        EXPECT_GE(b.upper[axis], sampled.upper[axis]);
        EXPECT_NEAR(b.lower[axis], sampled.lower[axis], 1e-3f);
        EXPECT_NEAR(b.upper[axis], sampled.upper[axis], 1e-3f);
    }
}

TEST(Geometry, TMaxIsHonouredAndExclusive) {
    Geometry g;
    g.AddSphere({0, 0, -5}, 1, 0);                                          // t = 4 along -z
    g.AddMesh({{-1, -1, 6}, {1, -1, 6}, {0, 1, 6}}, {}, {}, {0, 1, 2}, 0);  // t = 6 along +z
    g.AddCone({-3, 0, 0}, 1, {-3, 0.5f, 0}, 1, 0);                          // t = 2 along -x
    g.AddPlane({0, -3, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, 0);             // t = 3 along -y
    g.Build();
    const struct {
        Vec3 direction;
        float t;
    } cases[] = {{{0, 0, -1}, 4}, {{0, 0, 1}, 6}, {{-1, 0.1f, 0}, 0}, {{0, -1, 0}, 3}};
    for (const auto& c : cases) {
        Ray probe = MakeRay({0, 0, 0}, c.direction);
        SurfaceHit hit;
        ASSERT_TRUE(g.Intersect(probe, hit));
        const float t = hit.t;
        probe.tMax = t;
        EXPECT_FALSE(g.Intersect(probe, hit)) << t;
        EXPECT_FALSE(g.Occluded(probe));
        probe.tMax = std::nextafter(t, kInfinity);
        EXPECT_TRUE(g.Intersect(probe, hit));
        EXPECT_TRUE(g.Occluded(probe));
        EXPECT_EQ(hit.t, t);
        if (c.t > 0) {
            EXPECT_FLOAT_EQ(t, c.t);
        }
    }
}

TEST(Geometry, PrimitiveIdsAreSpheresTrianglesConesThenPlanes) {
    Geometry g;
    g.AddPlane({0, -10, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, 0);
    g.AddCone({0, 0, -20}, 1, {0, 1, -20}, 1, 0);
    g.AddMesh({{-1, 0, 20}, {1, 0, 20}, {0, 1, 20}}, {}, {}, {0, 1, 2}, 0);
    g.AddSphere({20, 0, 0}, 1, 0);
    g.AddMesh({{-1, 0, -1}, {1, 0, -1}, {0, 1, -1}, {-1, 0, -2}, {1, 0, -2}, {0, 1, -2}}, {}, {},
              {0, 1, 2, 3, 4, 5}, 0);
    g.AddSphere({-20, 0, 0}, 1, 0);
    g.Build();
    const struct {
        Ray ray;
        uint32_t id;
    } cases[] = {
        {MakeRay({0, 0, 0}, {1, 0, 0}), 0},         {MakeRay({0, 0, 0}, {-1, 0, 0}), 1},
        {MakeRay({0, 0.2f, 0}, {0, 0, 1}), 2},      {MakeRay({0, 0.2f, 0}, {0, 0, -1}), 3},
        {MakeRay({0, 0.2f, -1.5f}, {0, 0, -1}), 4}, {MakeRay({0, 0.5f, -30}, {0, 0, 1}), 5},
        {MakeRay({0, 0.5f, -20}, {0, 0, -1}), 5},   {MakeRay({0, 0, 0}, {0, -1, 0}), 6},
    };
    for (const auto& c : cases) {
        SurfaceHit hit;
        ASSERT_TRUE(g.Intersect(c.ray, hit));
        EXPECT_EQ(hit.primitive, c.id);
    }
    const GeometryStats stats = g.Stats();
    EXPECT_EQ(stats.primitives, 6u);
    EXPECT_EQ(stats.planes, 1u);
    EXPECT_GE(stats.bvhNodes, 1u);
    EXPECT_GE(stats.bvhBytes, stats.bvhNodes * 32 + 6 * 36);
    EXPECT_GE(stats.buildSeconds, 0.0);
}

// Random spheres (radius in [minRadius, maxRadius)), ten cones and triangles (vertices within
// triangleSize of their centre) in [-5, 5]^3: a scene of every bounded kind.
struct MixedShapes {
    int spheres;
    float minRadius, maxRadius;
    uint32_t triangles;
    float triangleSize;
};

void AddMixedShapes(Geometry& g, TestRandom& random, const MixedShapes& shapes) {
    for (int i = 0; i < shapes.spheres; ++i) {
        g.AddSphere(random.InBox(-5, 5), random.Uniform(shapes.minRadius, shapes.maxRadius), 0);
    }
    for (int i = 0; i < 10; ++i) {
        const Vec3 base = random.InBox(-5, 5);
        g.AddCone(base, random.Uniform(0, 1), base + random.UnitVector() * 2.0f,
                  random.Uniform(0, 1), 0);
    }
    std::vector<Vec3> positions;
    std::vector<uint32_t> indices;
    for (uint32_t i = 0; i < shapes.triangles; ++i) {
        const Vec3 c = random.InBox(-5, 5);
        for (int k = 0; k < 3; ++k) {
            positions.push_back(c + shapes.triangleSize * random.UnitVector());
        }
        indices.insert(indices.end(), {3 * i, 3 * i + 1, 3 * i + 2});
    }
    g.AddMesh(positions, {}, {}, indices, 0);
}

// AddMixedShapes over a floor plane at y = -6, then built.
void BuildMixedSceneOverAFloor(Geometry& g, TestRandom& random, const MixedShapes& shapes) {
    AddMixedShapes(g, random, shapes);
    g.AddPlane({0, -6, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, 0);
    g.Build();
}

TEST(Geometry, OccludedAgreesWithIntersectOnAMixedScene) {
    Geometry g;
    TestRandom random(3);
    BuildMixedSceneOverAFloor(g, random, {20, 0.2f, 1.0f, 60, 1.0f});
    int hits = 0;
    for (int i = 0; i < 3000; ++i) {
        const float tMax = i % 3 == 0 ? random.Uniform(0.5f, 8) : kInfinity;
        const Ray ray = MakeRay(random.InBox(-7, 7), random.UnitVector(), tMax);
        SurfaceHit hit;
        const bool any = g.Intersect(ray, hit);
        ASSERT_EQ(any, g.Occluded(ray));
        if (any) {
            ++hits;
            EXPECT_GT(hit.t, 0.0f);
            EXPECT_LT(hit.t, tMax);
            EXPECT_NEAR(glm::length(hit.geometricNormal), 1.0f, 1e-5f);
        }
    }
    EXPECT_GT(hits, 1000);
    EXPECT_LT(hits, 3000);
}

// IntersectPair's two hits are Intersect's, bit for bit, on a scene of every kind.
TEST(Geometry, IntersectPairGivesEachRayItsIntersectHit) {
    Geometry g;
    TestRandom random(5);
    BuildMixedSceneOverAFloor(g, random, {40, 0.2f, 1.0f, 300, 0.8f});
    const auto same = [](const SurfaceHit& x, const SurfaceHit& y) {
        return x.t == y.t && x.position == y.position && x.geometricNormal == y.geometricNormal &&
               x.shadingNormal == y.shadingNormal && x.uv == y.uv && x.material == y.material &&
               x.primitive == y.primitive;
    };
    int hits = 0;
    for (int i = 0; i < 3000; ++i) {
        const Ray a = MakeRay(random.InBox(-7, 7), random.UnitVector(),
                              i % 3 == 0 ? random.Uniform(0.5f, 8) : kInfinity);
        const Ray b = MakeRay(random.InBox(-7, 7), random.UnitVector());
        SurfaceHit aloneA, aloneB, pairA, pairB;
        const bool anyAloneA = g.Intersect(a, aloneA), anyAloneB = g.Intersect(b, aloneB);
        bool anyA = false, anyB = false;
        g.IntersectPair(a, pairA, anyA, b, pairB, anyB);
        ASSERT_EQ(anyA, anyAloneA) << "pair " << i;
        ASSERT_EQ(anyB, anyAloneB) << "pair " << i;
        if (anyA) {
            ASSERT_TRUE(same(pairA, aloneA)) << "pair " << i;
        }
        if (anyB) {
            ASSERT_TRUE(same(pairB, aloneB)) << "pair " << i;
        }
        hits += anyA + anyB;
    }
    EXPECT_GT(hits, 2000);
}

// The shadow cache's contract: whatever hint Occluded is given (none, the last occluder, an
// occluder of an unrelated ray), the answer is Occluded's without one. Shadow rays run from
// random points towards a light with tMax at the light, so that a hint often lies beyond
// tMax or off the ray; the scene mixes leaves of spheres only, triangles only and mixed kinds.
TEST(Geometry, OccludedWithAHintGivesTheSameAnswer) {
    Geometry g;
    TestRandom random(8);
    AddMixedShapes(g, random, {200, 0.1f, 0.6f, 300, 0.7f});
    g.Build();
    const Vec3 light(0.5f, 9.0f, -0.5f);
    uint32_t cache = Geometry::kNoOccluder;
    uint32_t stale = Geometry::kNoOccluder;
    int occluded = 0, sameOccluderAgain = 0;
    for (int i = 0; i < 20000; ++i) {
        // Neighbouring points, as neighbouring samples of an image are, with jumps.
        const Vec3 p = i % 50 == 0 ? random.InBox(-6, 6)
                                   : random.InBox(-6, 6) * 0.02f + Vec3(float(i % 7), -5.5f, 0.0f);
        const Vec3 toLight = light - p;
        const float distance = glm::length(toLight);
        const float tMax = i % 4 == 0 ? random.Uniform(0.1f, 1.0f) * distance : distance;
        const Ray ray{p, toLight / distance, tMax};
        const bool expected = g.Occluded(ray);
        uint32_t none = Geometry::kNoOccluder;
        ASSERT_EQ(g.Occluded(ray, none), expected) << "ray " << i;
        uint32_t unrelated = stale;
        ASSERT_EQ(g.Occluded(ray, unrelated), expected) << "ray " << i;
        const uint32_t before = cache;
        ASSERT_EQ(g.Occluded(ray, cache), expected) << "ray " << i;
        if (expected) {
            ++occluded;
            if (cache == before) ++sameOccluderAgain;
            if (i % 97 == 0) stale = cache;
        }
    }
    EXPECT_GT(occluded, 2000);
    // The cache earns its keep: consecutive shadow rays are often blocked by the same one.
    EXPECT_GT(sameOccluderAgain, occluded / 10);
}

// Shadow rays through glass spheres take every crossing from one query. It must be every
// root of every sphere on the segment, nearest first, as a brute-force scan finds them.
TEST(Geometry, SphereCrossingsAreEveryRootOnTheSegmentNearestFirst) {
    TestRandom random(77);
    std::vector<SphereShape> spheres;
    Geometry g;
    for (uint32_t i = 0; i < 400; ++i) {  // overlapping, nested and apart: a tree of many leaves
        spheres.push_back({random.InBox(-10, 10), random.Uniform(0.2f, 3.0f)});
        g.AddSphere(spheres.back().center, spheres.back().radius, i % 5);
    }
    g.Build();
    ASSERT_TRUE(g.SpheresOnly());
    int crossedMany = 0;
    for (int r = 0; r < 2000; ++r) {
        const Ray ray = MakeRay(random.InBox(-12, 12), random.UnitVector(), random.Uniform(1, 40));
        std::vector<Geometry::Crossing> expected;
        for (uint32_t i = 0; i < spheres.size(); ++i) {
            float t[2];
            const int roots = SphereRoots(spheres[i], ray.origin, ray.direction, ray.tMax, t);
            for (int k = 0; k < roots; ++k) expected.push_back({t[k], i, i % 5});
        }
        std::stable_sort(expected.begin(), expected.end(), [](const auto& a, const auto& b) {
            return a.t < b.t || (a.t == b.t && a.primitive < b.primitive);
        });
        crossedMany += expected.size() > 4;
        for (const size_t room : {size_t(64), size_t(3)}) {  // 3: only the nearest are kept
            std::vector<Geometry::Crossing> found(room);
            const size_t count = g.SphereCrossings(ray, found);
            ASSERT_EQ(count, std::min(room, expected.size())) << "ray " << r;
            for (size_t k = 0; k < count; ++k) {
                ASSERT_EQ(found[k].t, expected[k].t) << "ray " << r << " crossing " << k;
                ASSERT_EQ(found[k].primitive, expected[k].primitive) << "ray " << r;
                ASSERT_EQ(found[k].material, expected[k].material) << "ray " << r;
            }
        }
    }
    EXPECT_GT(crossedMany, 100);  // the scene is dense enough to test the order
}

TEST(Geometry, SphereCrossingsOfOneSurfaceTwiceComeInIdOrder) {
    Geometry g;
    g.AddSphere({0, 0, 0}, 1, 4);  // two materials on the very same surface
    g.AddSphere({0, 0, 0}, 1, 9);
    g.Build();
    Geometry::Crossing found[8];
    ASSERT_EQ(g.SphereCrossings(MakeRay({0, 0, -5}, {0, 0, 1}), found), 4u);
    EXPECT_EQ(found[0].t, found[1].t);
    EXPECT_EQ(found[0].material, 4u);
    EXPECT_EQ(found[1].material, 9u);
    EXPECT_LT(found[1].t, found[2].t);
    // From inside, only the far side; the segment ends before it, nothing.
    EXPECT_EQ(g.SphereCrossings(MakeRay({0, 0, 0}, {1, 0, 0}), found), 2u);
    EXPECT_EQ(g.SphereCrossings(MakeRay({0, 0, 0}, {1, 0, 0}, 0.5f), found), 0u);
}

TEST(Geometry, SpheresOnlyIsFalseWithAnyOtherShape) {
    Geometry spheres, withPlane, withTriangle, empty;
    for (Geometry* g : {&spheres, &withPlane, &withTriangle}) g->AddSphere({0, 0, 0}, 1, 0);
    withPlane.AddPlane({0, -2, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, 0);
    withTriangle.AddMesh({{0, 0, 3}, {1, 0, 3}, {0, 1, 3}}, {}, {}, {0, 1, 2}, 0);
    for (Geometry* g : {&spheres, &withPlane, &withTriangle}) g->Build();
    EXPECT_TRUE(spheres.SpheresOnly());
    EXPECT_FALSE(withPlane.SpheresOnly());
    EXPECT_FALSE(withTriangle.SpheresOnly());
    EXPECT_FALSE(empty.SpheresOnly());  // never built: the walk handles it
}

// Marked see-through, material 1's primitives no longer occlude: Occluded answers as a
// Geometry of the opaque ones alone does, over leaves of spheres only, triangles only, mixed
// kinds and planes alike. ShadowOf tells a ray that no opaque primitive blocks kSeeThrough
// wherever a see-through one is hit (the shadow walk must see it) and kOpen mostly elsewhere.
TEST(Geometry, OccludedLooksThroughSeeThroughMaterials) {
    Geometry marked, unmarked, opaque, seeThrough;
    TestRandom random(11);
    const auto own = [&](uint32_t material) -> Geometry& { return material ? seeThrough : opaque; };
    for (int i = 0; i < 150; ++i) {
        const Vec3 c = random.InBox(-5, 5);
        const float r = random.Uniform(0.1f, 0.6f);
        const uint32_t material = uint32_t(i % 2);
        for (Geometry* g : {&marked, &unmarked, &own(material)}) g->AddSphere(c, r, material);
    }
    for (int i = 0; i < 10; ++i) {
        const Vec3 base = random.InBox(-5, 5);
        const float rb = random.Uniform(0, 1), ra = random.Uniform(0, 1);
        const Vec3 apex = base + random.UnitVector() * 2.0f;
        const uint32_t material = uint32_t(i % 2);
        for (Geometry* g : {&marked, &unmarked, &own(material)}) {
            g->AddCone(base, rb, apex, ra, material);
        }
    }
    for (uint32_t material = 0; material < 2; ++material) {
        std::vector<Vec3> positions;
        std::vector<uint32_t> indices;
        for (uint32_t i = 0; i < 200; ++i) {
            const Vec3 c = random.InBox(-5, 5);
            for (int k = 0; k < 3; ++k) positions.push_back(c + 0.7f * random.UnitVector());
            indices.insert(indices.end(), {3 * i, 3 * i + 1, 3 * i + 2});
        }
        for (Geometry* g : {&marked, &unmarked, &own(material)}) {
            g->AddMesh(positions, {}, {}, indices, material);
        }
    }
    for (Geometry* g : {&marked, &unmarked, &seeThrough}) {
        g->AddPlane({0, -6, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, 1);
    }
    marked.MarkSeeThrough({false, true});
    for (Geometry* g : {&marked, &unmarked, &opaque, &seeThrough}) g->Build();

    int blocked = 0, seenThrough = 0, crossing = 0, flaggedWithoutCrossing = 0;
    uint32_t cache = Geometry::kNoOccluder;
    for (int i = 0; i < 20000; ++i) {
        const float tMax = i % 3 == 0 ? random.Uniform(0.5f, 8) : kInfinity;
        const Ray ray = MakeRay(random.InBox(-7, 7), random.UnitVector(), tMax);
        const bool expected = opaque.Occluded(ray);
        ASSERT_EQ(marked.Occluded(ray), expected) << "ray " << i;
        const Geometry::Shadow shadow = marked.ShadowOf(ray, cache);
        ASSERT_EQ(shadow == Geometry::Shadow::kBlocked, expected) << "ray " << i;
        blocked += expected;
        seenThrough += unmarked.Occluded(ray) && !expected;
        if (expected) continue;
        const bool crosses = seeThrough.Occluded(ray);
        if (crosses) {
            ++crossing;
            ASSERT_EQ(shadow, Geometry::Shadow::kSeeThrough) << "ray " << i;
        } else {
            flaggedWithoutCrossing += shadow == Geometry::Shadow::kSeeThrough;
        }
    }
    EXPECT_GT(blocked, 2000);
    EXPECT_GT(seenThrough, 3000);  // the see-through half did block these before marking
    EXPECT_EQ(crossing, seenThrough);
    EXPECT_LT(flaggedWithoutCrossing, crossing / 20);  // the triangle filter lets few through
}

// rayfarm trace names the shape a ray hit from its primitive id: spheres, then each mesh's
// triangles, then cones, then planes, whatever order they were added in.
TEST(Geometry, ShapeOfNamesTheKindAndIndexOfAPrimitiveId) {
    Geometry g;
    g.AddPlane(Vec3(0, -5, 0), Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, 0, 1), 0);
    g.AddMesh({{0, 0, -2}, {1, 0, -2}, {0, 1, -2}}, {}, {}, {0, 1, 2}, 0);
    g.AddSphere(Vec3(10, 0, 0), 1.0f, 0);
    g.AddMesh({{0, 0, -9}, {1, 0, -9}, {0, 1, -9}, {1, 1, -9}}, {}, {}, {0, 1, 2, 1, 3, 2}, 0);
    g.AddCone(Vec3(-10, 0, 0), 1.0f, Vec3(-10, 2, 0), 0.5f, 0);
    g.AddSphere(Vec3(20, 0, 0), 1.0f, 0);
    g.Build();
    using Kind = Geometry::ShapeKind;
    const std::vector<std::tuple<Kind, uint32_t, uint32_t>> expected{
        {Kind::kSphere, 0, 0},   {Kind::kSphere, 1, 0},   {Kind::kTriangle, 0, 0},
        {Kind::kTriangle, 0, 1}, {Kind::kTriangle, 1, 1}, {Kind::kCone, 0, 0},
        {Kind::kPlane, 0, 0}};
    for (uint32_t id = 0; id < expected.size(); ++id) {
        const Geometry::ShapeName shape = g.ShapeOf(id);
        EXPECT_EQ(std::tuple(shape.kind, shape.index, shape.mesh), expected[id]) << id;
    }
    // And the ids are the ones hits report.
    SurfaceHit hit;
    ASSERT_TRUE(g.Intersect(Ray{Vec3(0.2f, 0.2f, 0), Vec3(0, 0, -1)}, hit));
    EXPECT_EQ(g.ShapeOf(hit.primitive).kind, Kind::kTriangle);
    EXPECT_EQ(g.ShapeOf(hit.primitive).mesh, 0u);
    ASSERT_TRUE(g.Intersect(Ray{Vec3(30, 0, 0), Vec3(0, -1, 0)}, hit));
    EXPECT_EQ(g.ShapeOf(hit.primitive).kind, Kind::kPlane);
    ASSERT_TRUE(g.Intersect(Ray{Vec3(20, 0, 5), Vec3(0, 0, -1)}, hit));
    EXPECT_EQ(g.ShapeOf(hit.primitive).index, 1u);
}

}  // namespace
}  // namespace rayfarm::render
