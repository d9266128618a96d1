// Whole-image checks of the tracer against analytic answers and the properties that define
// it: determinism across threads and tiles, penumbrae, lighter shadows, finite pixels. Here,
// beside BuildWorld, because each world is built from a scene description (and BuildWorld's
// split of see-through primitives into their own tree is part of what is checked).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "common/render/local_renderer.h"
#include "common/scene/build_world.h"

namespace rayfarm::scene {
namespace {

using render::GeometryStats;
using render::RayCounts;
using render::RenderLocal;
using render::RenderOutput;
using render::RenderSettings;
using render::World;

scene::Material Diffuse(double kd, double ka = 0.0) {
    scene::Material m;
    m.ka = Vec3d(ka);
    m.kd = Vec3d(kd);
    m.ks = Vec3d(0.0);
    return m;
}

World Build(const scene::Scene& s) {
    scene::MemoryFileSource files({});
    Expected<World> world = BuildWorld(s, files);
    EXPECT_TRUE(world.ok()) << world.status().message();
    return std::move(*world);
}

RenderSettings Small(int w, int h, int n = 2) {
    RenderSettings settings;
    settings.width = w;
    settings.height = h;
    settings.samplesPerAxis = n;
    settings.tileSize = 16;
    return settings;
}

void ExpectFinite(const image::Image& img) {
    for (const Color& c : img.pixels) {
        ASSERT_TRUE(std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z));
    }
}

// A camera looking straight down at the plane y = 0 from height 4.
scene::Scene TopDown() {
    scene::Scene s;
    s.camera.eye = Vec3d(0, 4, 0);
    s.camera.lookAt = Vec3d(0, 0, 0);
    s.camera.up = Vec3d(0, 0, -1);
    s.camera.verticalFovDegrees = 40;
    s.ambient = Vec3d(0.0);
    scene::Plane floor;
    floor.point = Vec3d(0, 0, 0);
    floor.normal = Vec3d(0, 1, 0);
    s.planes.push_back(floor);
    return s;
}

// Where the ray through a pixel centre meets the floor, by the same camera model (the
// world's, in render space; the eye is `s`'s).
Vec3 FloorPointAtPixelCentre(const World& world, const scene::Scene& s, int px, int py, int w,
                             int h) {
    render::Camera camera(world.camera, w, h);
    Ray ray = camera.GenerateRay(px + 0.5f, py + 0.5f);
    Vec3 origin = Vec3(s.camera.eye);
    float t = -origin.y / ray.direction.y;
    return origin + t * ray.direction;
}

TEST(RenderImage, DiffusePlaneUnderPointLightMatchesLambert) {
    scene::Scene s = TopDown();
    s.materials.push_back(Diffuse(0.8));
    scene::Light light;
    light.center = Vec3d(1.0, 3.0, 0.5);
    light.radius = 0;
    light.intensity = Vec3d(1.0);
    s.lights.push_back(light);
    World world = Build(s);
    const int w = 48, h = 36;
    RenderOutput out = RenderLocal(world, Small(w, h, 4), 2);
    ExpectFinite(out.image);
    for (int py = 2; py < h; py += 5) {
        for (int px = 2; px < w; px += 5) {
            Vec3 p = FloorPointAtPixelCentre(world, s, px, py, w, h);
            Vec3 l = glm::normalize(Vec3(light.center) - p);
            float expected = 0.8f * l.y;  // kd * Ip * cos(theta), normal (0, 1, 0)
            EXPECT_NEAR(out.image.at(px, py).x, expected, 0.01f * expected) << px << "," << py;
        }
    }
    EXPECT_EQ(out.rays.camera, uint64_t(w * h * 16));
    EXPECT_EQ(out.rays.shadow, uint64_t(w * h * 16));  // one per sample: a point light
    EXPECT_EQ(out.rays.reflection + out.rays.refraction, 0u);
}

TEST(RenderImage, AmbientOnlyIsKaTimesIa) {
    scene::Scene s = TopDown();
    s.materials.push_back(Diffuse(0.8, 0.5));
    s.ambient = Vec3d(0.4, 0.2, 0.1);
    World world = Build(s);
    RenderOutput out = RenderLocal(world, Small(20, 16), 1);
    for (const Color& c : out.image.pixels) {
        EXPECT_NEAR(c.x, 0.2f, 1e-6f);
        EXPECT_NEAR(c.y, 0.1f, 1e-6f);
        EXPECT_NEAR(c.z, 0.05f, 1e-6f);
    }
    EXPECT_EQ(out.rays.shadow, 0u);
}

scene::Scene EveryFeature() {
    scene::Scene s;
    s.camera.eye = Vec3d(0, 1.5, 5);
    s.camera.lookAt = Vec3d(0, 0.5, 0);
    s.background = Vec3d(0.1, 0.15, 0.3);
    s.materials.push_back(Diffuse(0.7, 0.1));
    scene::Material glossy = Diffuse(0.3, 0.05);
    glossy.ks = Vec3d(0.5);
    glossy.phongExponent = 60;
    glossy.reflectivity = Vec3d(0.5);
    glossy.gloss = 0.1;
    s.materials.push_back(glossy);
    scene::Material frosted = Diffuse(0.05, 0.0);
    frosted.transparency = Vec3d(0.85);
    frosted.ior = 1.5;
    frosted.translucency = 0.1;
    frosted.reflectivity = Vec3d(0.1);
    s.materials.push_back(frosted);
    scene::Plane floor;
    s.planes.push_back(floor);
    s.spheres.push_back({Vec3d(-1, 0.6, 0), 0.6, 1});
    s.spheres.push_back({Vec3d(0.8, 0.7, 0.3), 0.7, 2});
    scene::Mesh tri;
    tri.positions = {Vec3d(-2, 0, -1), Vec3d(2, 0, -1.5), Vec3d(0, 2, -1.5)};
    tri.indices = {0, 1, 2};
    s.meshes.push_back(tri);
    s.lights.push_back({Vec3d(2, 4, 3), 0.5, Vec3d(0.7)});
    s.lights.push_back({Vec3d(-3, 3, 2), 0.0, Vec3d(0.4)});
    return s;
}

TEST(RenderImage, SameBytesForAnyThreadCountAndTileSize) {
    World world = Build(EveryFeature());
    RenderSettings a = Small(40, 30, 4);
    a.tileSize = 8;
    a.lightSamples = 2;
    RenderSettings b = a;
    b.tileSize = 32;
    RenderSettings c = a;
    c.tileSize = 13;
    RenderOutput one = RenderLocal(world, a, 1);
    RenderOutput two = RenderLocal(world, b, 2);
    RenderOutput odd = RenderLocal(world, c, 2);
    ExpectFinite(one.image);
    ASSERT_EQ(one.image.pixels.size(), two.image.pixels.size());
    EXPECT_EQ(0, std::memcmp(one.image.pixels.data(), two.image.pixels.data(),
                             one.image.pixels.size() * sizeof(Color)));
    EXPECT_EQ(0, std::memcmp(one.image.pixels.data(), odd.image.pixels.data(),
                             one.image.pixels.size() * sizeof(Color)));
    EXPECT_EQ(one.rays.total(), two.rays.total());
    EXPECT_GT(one.rays.reflection, 0u);
    EXPECT_GT(one.rays.refraction, 0u);
}

TEST(RenderImage, SeedChangesTheNoiseOnly) {
    World world = Build(EveryFeature());
    RenderSettings a = Small(24, 18, 2);
    RenderSettings b = a;
    b.seed = 99;
    RenderOutput x = RenderLocal(world, a, 2), y = RenderLocal(world, b, 2);
    EXPECT_NE(0, std::memcmp(x.image.pixels.data(), y.image.pixels.data(),
                             x.image.pixels.size() * sizeof(Color)));
}

// A sphere over a floor lit from above. Returns, along a row of the floor crossing the
// shadow, the fraction of the light that arrives: the image over the same image rendered
// without the sphere. With `opaqueTwin`, an opaque sphere takes the very place of the first.
std::vector<float> ShadowProfile(double lightRadius, double transparency, RayCounts* rays,
                                 bool opaqueTwin = false) {
    auto render = [&](bool withSphere, RayCounts* counts) {
        scene::Scene s = TopDown();
        s.materials.push_back(Diffuse(0.8));
        scene::Material blocker = Diffuse(0.8);
        blocker.transparency = Vec3d(transparency);
        blocker.ior = 1.0;  // keep the test about shadows, not lensing
        s.materials.push_back(blocker);
        if (withSphere) s.spheres.push_back({Vec3d(0, 0.8, 0), 0.4, 1});
        if (withSphere && opaqueTwin) s.spheres.push_back({Vec3d(0, 0.8, 0), 0.4, 0});
        s.lights.push_back({Vec3d(0, 3.0, 0), lightRadius, Vec3d(1.0)});
        // Look from the side so the floor under the sphere is visible in front of it.
        s.camera.eye = Vec3d(0, 4, 2.5);
        s.camera.up = Vec3d(0, 1, 0);
        s.camera.verticalFovDegrees = 50;
        World world = Build(s);
        RenderSettings settings = Small(80, 60, 4);
        settings.lightSamples = 4;
        RenderOutput out = RenderLocal(world, settings, 2);
        ExpectFinite(out.image);
        if (counts) *counts = out.rays;
        return out.image;
    };
    image::Image shadowed = render(true, rays);
    image::Image open = render(false, nullptr);
    std::vector<float> row;
    for (int x = 0; x < 80; ++x) row.push_back(shadowed.at(x, 34).x / open.at(x, 34).x);
    return row;
}

int CountBetween(const std::vector<float>& row, float lo, float hi) {
    int count = 0;
    for (float v : row) count += v > lo && v < hi;
    return count;
}

TEST(RenderImage, PenumbraForSphericalLightsOnly) {
    RayCounts pointRays, areaRays;
    std::vector<float> hard = ShadowProfile(0.0, 0.0, &pointRays);
    std::vector<float> soft = ShadowProfile(0.6, 0.0, &areaRays);
    EXPECT_LT(*std::min_element(hard.begin(), hard.end()), 0.01f);  // an umbra
    EXPECT_NEAR(hard.front(), 1.0f, 1e-6f);                         // and open floor
    // Partly lit pixels: a point light leaves only the filter's blur at each edge.
    int hardGrey = CountBetween(hard, 0.1f, 0.9f);
    int softGrey = CountBetween(soft, 0.1f, 0.9f);
    EXPECT_LE(hardGrey, 6);
    EXPECT_GE(softGrey, hardGrey + 8);
    // The point light costs one shadow ray per sample, whatever --light-samples says.
    EXPECT_LT(pointRays.shadow * 3, areaRays.shadow);
}

TEST(RenderImage, ShadowBehindGlassIsLighterThanBehindOpaque) {
    std::vector<float> opaque = ShadowProfile(0.0, 0.0, nullptr);
    std::vector<float> glass = ShadowProfile(0.0, 0.7, nullptr);
    const int centre = 40;
    EXPECT_LT(opaque[centre], 0.01f);
    // Two crossings of a surface of transparency 0.7 let 0.49 of the light through.
    EXPECT_NEAR(glass[centre], 0.49f, 0.02f);
}

// An opaque surface blocks the light whatever see-through surface lies at the same place:
// a shadow ray that crossed the glass first must not step past its opaque twin.
TEST(RenderImage, OpaqueSurfaceBlocksLightEvenWhereGlassCoincidesWithIt) {
    std::vector<float> twins = ShadowProfile(0.0, 0.7, nullptr, true);
    EXPECT_LT(twins[40], 0.01f);
}

// Shadows through see-through spheres take all their crossings from one query; every other
// shape's are walked one by one. Over glass spheres that do not touch, both must give the very
// same image: a glass triangle under the floor, out of every ray's way, makes the walk run.
TEST(RenderImage, GlassSpheresShadowTheSameWhetherCrossedAtOnceOrWalked) {
    scene::Scene s = TopDown();
    s.materials.push_back(Diffuse(0.8));
    for (const double transparency : {0.7, 0.4}) {
        scene::Material glass = Diffuse(0.3);
        glass.transparency = Vec3d(transparency);
        glass.ior = 1.0;
        s.materials.push_back(glass);
    }
    s.spheres.push_back({Vec3d(-0.3, 0.8, 0), 0.3, 1});
    s.spheres.push_back({Vec3d(0.35, 1.5, 0.1), 0.25, 2});  // above the first, apart from it
    s.spheres.push_back({Vec3d(0.2, 0.5, -0.4), 0.2, 1});
    s.lights.push_back({Vec3d(0.2, 3.0, 0), 0.5, Vec3d(1.0)});
    RenderSettings settings = Small(64, 48, 3);
    settings.lightSamples = 4;
    const World atOnce = Build(s);
    ASSERT_TRUE(atOnce.seeThrough.SpheresOnly());
    scene::Mesh hidden;
    hidden.positions = {Vec3d(5, -3, 5), Vec3d(6, -3, 5), Vec3d(5, -3, 6)};
    hidden.indices = {0, 1, 2};
    hidden.material = 1;
    s.meshes.push_back(hidden);
    const World walked = Build(s);
    ASSERT_FALSE(walked.seeThrough.SpheresOnly());
    const RenderOutput a = RenderLocal(atOnce, settings, 2);
    const RenderOutput b = RenderLocal(walked, settings, 2);
    ASSERT_EQ(a.image.pixels.size(), b.image.pixels.size());
    EXPECT_EQ(0, std::memcmp(a.image.pixels.data(), b.image.pixels.data(),
                             a.image.pixels.size() * sizeof(Color)));
    EXPECT_EQ(a.rays.shadow, b.rays.shadow);  // the same crossings, counted alike
    // And the glass does stand in the light's way: part of the floor is in lighter shadow.
    scene::Scene bare = TopDown();
    bare.materials = s.materials;
    bare.lights = s.lights;
    const RenderOutput open = RenderLocal(Build(bare), settings, 2);
    int lighterShadow = 0;
    for (size_t i = 0; i < a.image.pixels.size(); ++i) {
        const float share = a.image.pixels[i].x / open.image.pixels[i].x;
        lighterShadow += share > 0.1f && share < 0.9f;
    }
    EXPECT_GT(lighterShadow, 200);
}

// The walk, for other shapes: a glass quad (two triangles) filters the light once.
TEST(RenderImage, ShadowThroughAGlassQuadIsFilteredOnce) {
    const auto render = [](bool withQuad) {
        scene::Scene s = TopDown();
        s.materials.push_back(Diffuse(0.8));
        scene::Material glass = Diffuse(0.8);
        glass.transparency = Vec3d(0.7);
        glass.ior = 1.0;
        s.materials.push_back(glass);
        if (withQuad) {
            scene::Mesh quad;
            quad.positions = {Vec3d(-0.5, 1, -0.5), Vec3d(0.5, 1, -0.5), Vec3d(0.5, 1, 0.5),
                              Vec3d(-0.5, 1, 0.5)};
            quad.indices = {0, 1, 2, 0, 2, 3};
            quad.material = 1;
            s.meshes.push_back(quad);
        }
        s.lights.push_back({Vec3d(0, 3.0, 0), 0.0, Vec3d(1.0)});
        s.camera.eye = Vec3d(0, 4, 2.5);
        s.camera.up = Vec3d(0, 1, 0);
        s.camera.verticalFovDegrees = 50;
        return RenderLocal(Build(s), Small(80, 60, 4), 2).image;
    };
    const image::Image shadowed = render(true);
    const image::Image open = render(false);
    EXPECT_NEAR(shadowed.at(40, 34).x / open.at(40, 34).x, 0.7f, 0.02f);
}

// The second tree of see-through primitives is memory the figures must show.
TEST(RenderImage, GeometryFiguresCountTheSeeThroughTree) {
    scene::Scene s = TopDown();
    s.materials.push_back(Diffuse(0.8));
    scene::Material glass = Diffuse(0.8);
    glass.transparency = Vec3d(0.9);
    s.materials.push_back(glass);
    s.spheres.push_back({Vec3d(-1, 0.5, 0), 0.4, 0});
    const World opaque = Build(s);
    EXPECT_EQ(render::WorldGeometryStats(opaque).seeThroughPrimitives, 0u);
    EXPECT_EQ(render::WorldGeometryStats(opaque).bvhBytes, opaque.geometry.Stats().bvhBytes);
    s.spheres.push_back({Vec3d(1, 0.5, 0), 0.4, 1});
    const World withGlass = Build(s);
    const GeometryStats stats = render::WorldGeometryStats(withGlass);
    EXPECT_EQ(stats.seeThroughPrimitives, 1u);
    EXPECT_GT(stats.bvhBytes, withGlass.geometry.Stats().bvhBytes);
}

TEST(RenderImage, DepthZeroIsBlackAndDepthLimitsHold) {
    World world = Build(EveryFeature());
    RenderSettings s = Small(16, 12, 1);
    s.maxDepth = 0;
    RenderOutput none = RenderLocal(world, s, 1);
    for (const Color& c : none.image.pixels) EXPECT_EQ(c, Color(0.0f));
    s.maxDepth = 1;
    RenderOutput direct = RenderLocal(world, s, 1);
    EXPECT_EQ(direct.rays.reflection + direct.rays.refraction, 0u);
    s.maxDepth = 64;
    RenderOutput deep = RenderLocal(world, s, 1);
    ExpectFinite(deep.image);
    EXPECT_GT(deep.rays.reflection, 0u);
}

}  // namespace
}  // namespace rayfarm::scene
