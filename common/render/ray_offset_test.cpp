#include "common/render/ray_offset.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/geometry/frame.h"
#include "common/render/geometry.h"
#include "common/render/test_random.h"
#include "common/util/rng.h"

namespace rayfarm::render {
namespace {

using test::TestRandom;

constexpr float kScales[] = {1e-4f, 1e-2f, 1.0f, 1e2f, 1e4f, 1e6f};
constexpr int kRaysPerScale = 1000;

Vec3 Reflect(const Vec3& d, const Vec3& n) { return d - 2.0f * glm::dot(d, n) * n; }

TEST(OffsetRayOrigin, MovesAlongTheNormalOnTheDirectionsSide) {
    const Vec3 p(1, 2, 3), n(0, 0, 1);
    const Vec3 up = OffsetRayOrigin(p, n, {0, 0.5f, 1});
    const Vec3 down = OffsetRayOrigin(p, n, {0, 0.5f, -1});
    EXPECT_GT(up.z, p.z);
    EXPECT_LT(down.z, p.z);
    EXPECT_EQ(up.x, p.x);  // no normal component, no move
    EXPECT_EQ(down.y, p.y);
    // The same whichever way the normal was given.
    EXPECT_EQ(OffsetRayOrigin(p, -n, {0, 0.5f, 1}), up);
    // At the render-space origin there is still a move.
    EXPECT_GT(OffsetRayOrigin(Vec3(0), n, n).z, 0.0f);
}

TEST(OffsetRayOrigin, MoveScalesWithThePoint) {
    TestRandom random(1);
    for (const float scale : kScales) {
        for (int i = 0; i < 200; ++i) {
            const Vec3 p = scale * random.InBox(-1, 1);
            const Vec3 n = random.UnitVector();
            const float size = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
            const Vec3 moved = OffsetRayOrigin(p, n, n);
            const float distance = glm::length(moved - p);
            EXPECT_GT(glm::dot(moved - p, n), 0.0f);
            // Hundreds of ulps of the largest coordinate: enough, and no more.
            EXPECT_GT(distance, size * 1e-6f) << scale;
            EXPECT_LT(distance, size * 1e-4f) << scale;
        }
    }
}

// Double-precision signed distance of q from the plane through `point` with normal `n`.
double SignedDistance(const Vec3& q, const Vec3& point, const Vec3d& n) {
    return glm::dot(Vec3d(q) - Vec3d(point), n);
}

TEST(OffsetRayOrigin, ReflectedRaysLeaveSpheresAtEveryScale) {
    TestRandom random(2);
    for (const float scale : kScales) {
        int checkedInside = 0;
        for (int i = 0; i < kRaysPerScale; ++i) {
            const Vec3 center = scale * random.InBox(-2, 2);
            const float radius = scale * random.Uniform(0.05f, 1.0f);
            Geometry g;
            g.AddSphere(center, radius, 0);
            g.Build();
            const Vec3 origin = center + 4.0f * radius * random.UnitVector();
            const Vec3 target = center + 0.95f * radius * random.UnitVector();
            const Ray ray{origin, glm::normalize(target - origin)};
            SurfaceHit hit;
            ASSERT_TRUE(g.Intersect(ray, hit));

            const Vec3 reflected = Reflect(ray.direction, hit.geometricNormal);
            const Vec3 outside = OffsetRayOrigin(hit.position, hit.geometricNormal, reflected);
            EXPECT_GT(glm::length(Vec3d(outside) - Vec3d(center)), double(radius)) << scale;
            SurfaceHit again;
            EXPECT_FALSE(g.Intersect({outside, reflected}, again))
                << "scale " << scale << " re-hit at t " << again.t;

            // Going in: strictly inside, and the next hit is the far side, not the same point.
            const Vec3 inside = OffsetRayOrigin(hit.position, hit.geometricNormal, ray.direction);
            EXPECT_LT(glm::length(Vec3d(inside) - Vec3d(center)), double(radius)) << scale;
            const float cosine = -glm::dot(ray.direction, hit.geometricNormal);
            if (cosine > 0.05f) {
                ASSERT_TRUE(g.Intersect({inside, ray.direction}, again));
                const float chord = 2.0f * radius * cosine;
                // Near grazing the chord is sensitive to where the point sits; it stays close.
                EXPECT_NEAR(again.t, chord, 0.01f * chord) << scale;
                ++checkedInside;
            }
        }
        EXPECT_GT(checkedInside, kRaysPerScale / 2);
    }
}

TEST(OffsetRayOrigin, ReflectedAndTransmittedRaysLeavePlanesAtEveryScale) {
    TestRandom random(3);
    for (const float scale : kScales) {
        for (int i = 0; i < kRaysPerScale; ++i) {
            const Vec3 point = scale * random.InBox(-2, 2);
            const Vec3 normal = random.UnitVector();
            const Frame frame = Frame::FromAxis(normal);
            Geometry g;
            g.AddPlane(point, normal, frame.u, frame.v, 0);
            g.Build();
            const Vec3 target = point + scale * random.Uniform(-1, 1) * frame.u +
                                scale * random.Uniform(-1, 1) * frame.v;
            const Vec3 origin = target + scale * random.Uniform(0.1f, 3.0f) * random.UnitVector();
            const Ray ray{origin, glm::normalize(target - origin)};
            SurfaceHit hit;
            if (!g.Intersect(ray, hit)) continue;  // the origin fell on the plane's far side
            const Vec3d n(normal);
            const double originSide = SignedDistance(origin, point, n);

            const Vec3 reflected = Reflect(ray.direction, hit.geometricNormal);
            const Vec3 back = OffsetRayOrigin(hit.position, hit.geometricNormal, reflected);
            EXPECT_GT(SignedDistance(back, point, n) * originSide, 0.0) << scale;
            SurfaceHit again;
            EXPECT_FALSE(g.Intersect({back, reflected}, again)) << scale << " t " << again.t;

            const Vec3 through = OffsetRayOrigin(hit.position, hit.geometricNormal, ray.direction);
            EXPECT_LT(SignedDistance(through, point, n) * originSide, 0.0) << scale;
            EXPECT_FALSE(g.Intersect({through, ray.direction}, again)) << scale << " t " << again.t;
        }
    }
}

TEST(OffsetRayOrigin, ReflectedAndTransmittedRaysLeaveTrianglesAtEveryScale) {
    TestRandom random(4);
    for (const float scale : kScales) {
        int checked = 0;
        for (int i = 0; i < kRaysPerScale; ++i) {
            const Vec3 p0 = scale * random.InBox(-2, 2);
            const Vec3 p1 = p0 + scale * random.InBox(-1, 1);
            const Vec3 p2 = p0 + scale * random.InBox(-1, 1);
            const Vec3d cross = glm::cross(Vec3d(p1) - Vec3d(p0), Vec3d(p2) - Vec3d(p0));
            const double area = glm::length(cross);
            if (area < 0.05 * double(scale) * double(scale)) continue;  // keep them well shaped
            Geometry g;
            g.AddMesh({p0, p1, p2}, {}, {}, {0, 1, 2}, 0);
            g.Build();
            float b1 = random.Uniform(0.02f, 0.96f);
            float b2 = random.Uniform(0.02f, 0.96f);
            if (b1 + b2 > 0.98f) {  // fold back into the triangle
                b1 = 0.98f - b1;
                b2 = 0.98f - b2;
            }
            const Vec3 target = p0 + b1 * (p1 - p0) + b2 * (p2 - p0);
            const Vec3 origin = target + scale * random.Uniform(0.1f, 3.0f) * random.UnitVector();
            const Ray ray{origin, glm::normalize(target - origin)};
            SurfaceHit hit;
            if (!g.Intersect(ray, hit)) continue;  // grazing, or missed by rounding at an edge
            ++checked;
            const Vec3d n = cross / area;
            const double originSide = SignedDistance(origin, p0, n);

            const Vec3 reflected = Reflect(ray.direction, hit.geometricNormal);
            const Vec3 back = OffsetRayOrigin(hit.position, hit.geometricNormal, reflected);
            EXPECT_GT(SignedDistance(back, p0, n) * originSide, 0.0) << scale;
            SurfaceHit again;
            EXPECT_FALSE(g.Intersect({back, reflected}, again)) << scale << " t " << again.t;

            const Vec3 through = OffsetRayOrigin(hit.position, hit.geometricNormal, ray.direction);
            EXPECT_LT(SignedDistance(through, p0, n) * originSide, 0.0) << scale;
            EXPECT_FALSE(g.Intersect({through, ray.direction}, again)) << scale << " t " << again.t;
        }
        EXPECT_GT(checked, kRaysPerScale / 2);
    }
}

}  // namespace
}  // namespace rayfarm::render
