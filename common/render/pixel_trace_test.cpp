#include "common/render/pixel_trace.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "common/render/integrator.h"
#include "common/render/local_renderer.h"

namespace rayfarm::render {
namespace {

bool SameBits(const Color& a, const Color& b) { return std::memcmp(&a, &b, sizeof(Color)) == 0; }

// A mirror sphere straight ahead of the camera (render space: the eye at the origin, looking
// down -z), alone, lit by a point light and a spherical one.
World MirrorSphereWorld() {
    World world;
    MaterialData mirror;
    mirror.kd = Color(0.1f);
    mirror.ks = Color(0.2f);
    mirror.phongExponent = 20;
    mirror.reflectivity = Color(0.8f);
    world.materials = {mirror};
    world.geometry.AddSphere(Vec3(0, 0, -5), 1.0f, 0);
    world.geometry.Build();
    world.lights.push_back({Vec3(3, 4, 0), 0.0f, Color(0.8f)});
    world.lights.push_back({Vec3(-3, 4, -2), 0.5f, Color(0.5f)});
    world.background = Color(0.1f, 0.2f, 0.4f);
    world.ambient = Color(0.05f);
    return world;
}

RenderSettings Small() {
    RenderSettings s;
    s.width = 33;
    s.height = 25;
    s.samplesPerAxis = 3;
    s.lightSamples = 2;
    s.tileSize = 8;
    return s;
}

TEST(PixelTrace, TheTracedSampleAndPixelAreTheRenderersBitForBit) {
    const World world = MirrorSphereWorld();
    const RenderSettings settings = Small();
    const RenderOutput image = RenderLocal(world, settings, 2);
    Integrator plain(world, settings);
    std::vector<Color> radiance(9);
    for (const auto& [px, py] : {std::pair{16, 12}, {0, 0}, {32, 24}, {16, 3}, {5, 20}}) {
        RayCounts rays;
        plain.SamplePixel(px, py, radiance.data(), rays);
        for (int sample : {0, 4, 8}) {
            Expected<PixelTrace> trace = TracePixel(world, settings, px, py, sample);
            ASSERT_TRUE(trace.ok()) << trace.status().message();
            EXPECT_TRUE(SameBits(trace->storedColor, radiance[size_t(sample)]))
                << px << "," << py << " sample " << sample;
            EXPECT_TRUE(SameBits(trace->tracedColor, radiance[size_t(sample)]));
            EXPECT_TRUE(SameBits(trace->pixel, image.image.at(px, py)));
            ASSERT_FALSE(trace->tree.rays().empty());
            // The camera ray's contribution is the sample.
            EXPECT_TRUE(SameBits(trace->tree.rays()[0].contribution, trace->tracedColor));
        }
    }
}

TEST(PixelTrace, AMirrorSpheresCameraRayHitsItAndAReflectionRayFollows) {
    const World world = MirrorSphereWorld();
    Expected<PixelTrace> trace = TracePixel(world, Small(), 16, 12, 4);  // the centre
    ASSERT_TRUE(trace.ok()) << trace.status().message();
    const std::vector<TracedRay>& rays = trace->tree.rays();
    ASSERT_GE(rays.size(), 4u);
    const TracedRay& camera = rays[0];
    EXPECT_EQ(camera.kind, RayKind::kCamera);
    EXPECT_EQ(camera.depth, 1);
    EXPECT_EQ(camera.parent, -1);
    ASSERT_TRUE(camera.hit);
    EXPECT_EQ(camera.surface.primitive, 0u);  // the sphere
    EXPECT_EQ(camera.surface.material, 0u);
    EXPECT_NEAR(camera.surface.t, 4.0f, 0.01f);  // its near side, 4 units ahead
    // Then its shadow rays, one to the point light and two light samples of the sphere light,
    // and the mirror ray, which comes back towards the camera and misses everything.
    std::vector<RayKind> childKinds;
    for (const TracedRay& ray : rays) {
        if (ray.parent == 0) childKinds.push_back(ray.kind);
    }
    EXPECT_EQ(childKinds, (std::vector<RayKind>{RayKind::kShadow, RayKind::kLightSample,
                                                RayKind::kLightSample, RayKind::kReflection}));
    const TracedRay& reflection = rays.back();
    EXPECT_EQ(reflection.kind, RayKind::kReflection);
    EXPECT_EQ(reflection.depth, 2);
    EXPECT_GT(reflection.direction.z, 0.9f);  // back towards the eye
    EXPECT_FALSE(reflection.hit);
    EXPECT_TRUE(SameBits(reflection.radiance, world.background));
    EXPECT_TRUE(SameBits(reflection.weight, Color(0.8f)));
    for (const TracedRay& ray : rays) EXPECT_FALSE(ray.NonFinite());
}

TEST(PixelTrace, APixelOutsideTheFrameOrASampleOutsideThePixelIsRefused) {
    const World world = MirrorSphereWorld();
    EXPECT_FALSE(TracePixel(world, Small(), 33, 0, 0).ok());
    EXPECT_FALSE(TracePixel(world, Small(), 0, -1, 0).ok());
    const Expected<PixelTrace> sample = TracePixel(world, Small(), 0, 0, 9);
    ASSERT_FALSE(sample.ok());
    EXPECT_NE(sample.status().message().find("0 to 8"), std::string::npos);
}

}  // namespace
}  // namespace rayfarm::render
