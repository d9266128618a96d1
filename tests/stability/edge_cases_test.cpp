// Scenes at the edges of what floats and the SDL allow: grazing rays, rays through shared
// edges and vertices, degenerate triangles, a camera inside a sphere, extreme Phong exponents
// and indices of refraction, lights of radius 0 and larger than the scene, a light inside an
// object, depth limits 0 and 64, 1x1 textures and uv far outside [0, 1]. Each case asserts what
// a correct tracer must do, and every image must be finite.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "common/geometry/constants.h"
#include "common/render/geometry.h"
#include "common/render/ray_offset.h"
#include "common/render/texture.h"
#include "common/util/rng.h"
#include "tests/stability/stability_util.h"

namespace rayfarm::stability {
namespace {

using render::Geometry;
using render::SurfaceHit;

Vec3 RandomDirection(uint64_t seed, uint64_t i) {
    const util::Uniform2 u = util::ToUniform2(util::HashCombine(seed, i));
    const float z = 1.0f - 2.0f * u.u;
    const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
    const float phi = kTwoPi * u.v;
    return {r * std::cos(phi), r * std::sin(phi), z};
}

// A closed, consistently indexed sphere: an octahedron subdivided `levels` times, vertices
// pushed onto the unit sphere; shared edges share their vertex indices.
scene::Mesh Icosphere(int levels, double radius, const Vec3d& center) {
    std::vector<Vec3d> p = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    std::vector<uint32_t> idx = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4,
                                 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
    for (int level = 0; level < levels; ++level) {
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoints;
        auto mid = [&](uint32_t a, uint32_t b) {
            const auto key = std::minmax(a, b);
            auto it = midpoints.find(key);
            if (it != midpoints.end()) return it->second;
            p.push_back(glm::normalize(p[a] + p[b]));
            return midpoints[key] = uint32_t(p.size() - 1);
        };
        std::vector<uint32_t> next;
        for (size_t t = 0; t < idx.size(); t += 3) {
            const uint32_t a = idx[t], b = idx[t + 1], c = idx[t + 2];
            const uint32_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
            next.insert(next.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
        }
        idx = std::move(next);
    }
    scene::Mesh m;
    m.name = "icosphere";
    for (const Vec3d& v : p) m.positions.push_back(center + radius * v);
    m.indices = idx;
    return m;
}

Geometry GeometryOf(const scene::Mesh& mesh) {
    Geometry g;
    std::vector<Vec3> positions;
    for (const Vec3d& v : mesh.positions) positions.push_back(Vec3(v));
    g.AddMesh(positions, {}, {}, mesh.indices, 0);
    g.Build();
    return g;
}

bool Finite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// ---- Grazing rays ---------------------------------------------------------------------------

// A ray from the eye hits a surface; the shadow ray from there to a light at the eye must not
// hit that same surface again: at grazing angles the offset origin is the only thing between a
// surface and itself. (Another object may rightly be hit: a view ray that misses a sphere by a
// millionth of its radius can have a shadow ray that grazes it, since the offset moves the
// origin; that is a near-tangent occluder, not acne.) Sphere, plane and two triangles, at every
// scale.
TEST(GrazingTest, ShadowRaysBackToTheEyeNeverHitTheirOwnSurface) {
    for (const float scale : {1e-4f, 1.0f, 1e6f}) {
        Geometry g;
        g.AddSphere(Vec3(0, 0, -5) * scale, 1.0f * scale, 0);  // id 0
        // A big triangle pair (ids 1, 2), seen nearly edge-on from the origin.
        std::vector<Vec3> quad = {Vec3(3, -2, 2) * scale, Vec3(3.01f, -2, -40) * scale,
                                  Vec3(3.01f, 3, -40) * scale, Vec3(3, 3, 2) * scale};
        g.AddMesh(quad, {}, {}, {0, 1, 2, 0, 2, 3}, 0);
        g.AddPlane(Vec3(0, -1, 0) * scale, Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, 0, 1), 0);  // 3
        g.Build();
        auto surface = [](uint32_t primitive) { return primitive == 2 ? 1u : primitive; };
        int hits = 0, self = 0, bad = 0;
        for (int i = 0; i < 20000; ++i) {
            // Directions concentrated near the sphere's silhouette (asin(1/5) from -z), the
            // plane's horizon and the quad's edge-on view, plus a uniform share.
            Vec3 d = RandomDirection(7, uint64_t(i));
            const int kind = i % 4;
            const float tiny = std::pow(10.0f, -1.0f - float(i % 7));
            const float angle = 0.2013579f + (i % 8 < 4 ? tiny : -tiny);
            const float phi = float(i);
            if (kind == 0) {
                d = Vec3(std::sin(angle) * std::cos(phi), std::sin(angle) * std::sin(phi),
                         -std::cos(angle));
            }
            if (kind == 1) d = Vec3(std::cos(phi), -tiny, std::sin(phi));
            if (kind == 2) d = Vec3(1, 0.3f * std::sin(phi), -1.0f / tiny);
            d = glm::normalize(d);
            SurfaceHit hit;
            if (!g.Intersect(Ray{Vec3(0.0f), d}, hit)) continue;
            ++hits;
            if (!Finite(hit.position) || !Finite(hit.geometricNormal)) {
                ++bad;
                continue;
            }
            const Vec3 toEye = glm::normalize(-hit.position);
            const Vec3 origin = render::OffsetRayOrigin(hit.position, hit.geometricNormal, toEye);
            const Vec3 l = glm::normalize(-origin);
            SurfaceHit blocker;
            if (g.Intersect(Ray{origin, l, glm::length(origin)}, blocker) &&
                surface(blocker.primitive) == surface(hit.primitive)) {
                ++self;
            }
        }
        EXPECT_GT(hits, 10000) << "scale " << scale;
        EXPECT_EQ(bad, 0) << "scale " << scale;
        EXPECT_EQ(self, 0) << "of " << hits << " at scale " << scale;
    }
}

TEST(GrazingTest, GrazingHitsLieOnTheSurface) {
    Geometry g;
    g.AddSphere(Vec3(0, 0, -5), 1.0f, 0);
    g.AddPlane(Vec3(0, -1, 0), Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, 0, 1), 0);
    g.Build();
    for (int e = 1; e <= 8; ++e) {
        const float tiny = std::pow(10.0f, -float(e));
        // Tangent to the sphere, missing its centre by (1 - tiny) radii.
        const Vec3 o(1.0f - tiny, 0.0f, 0.0f);
        SurfaceHit hit;
        if (g.Intersect(Ray{o, Vec3(0, 0, -1)}, hit)) {
            EXPECT_NEAR(glm::length(hit.position - Vec3(0, 0, -5)), 1.0f, 1e-5f) << tiny;
            EXPECT_NEAR(glm::length(hit.geometricNormal), 1.0f, 1e-5f);
        }
        EXPECT_FALSE(g.Intersect(Ray{Vec3(1.0f + 1e-3f, 0, 0), Vec3(0, 0, -1)}, hit));
        // Down onto the plane at an angle of `tiny` radians.
        if (g.Intersect(Ray{Vec3(0, 0, 10), glm::normalize(Vec3(0, -tiny, 1))}, hit)) {
            EXPECT_TRUE(Finite(hit.position));
            EXPECT_NEAR(hit.position.y, -1.0f, 1e-6f * std::max(1.0f, glm::length(hit.position)));
        }
    }
}

// ---- Watertight meshes -----------------------------------------------------------------------

// Rays aimed exactly at shared vertices and edge points of a closed mesh from outside must hit
// it: no ray may slip through the crack between two triangles.
TEST(WatertightTest, RaysThroughSharedVerticesAndEdgesHit) {
    const scene::Mesh mesh = Icosphere(3, 1.0, Vec3d(0.0));
    const Geometry g = GeometryOf(mesh);
    int misses = 0, rays = 0;
    for (size_t t = 0; t < mesh.indices.size(); t += 3) {
        const Vec3 a = Vec3(mesh.positions[mesh.indices[t]]);
        const Vec3 b = Vec3(mesh.positions[mesh.indices[t + 1]]);
        for (const Vec3& target : {a, 0.5f * (a + b), 0.25f * a + 0.75f * b}) {
            for (int k = 0; k < 4; ++k) {
                // From outside, through the target, towards the inside of the mesh.
                Vec3 from = 3.0f * glm::normalize(target + 0.6f * RandomDirection(t, uint64_t(k)));
                const Vec3 d = glm::normalize(target - from);
                SurfaceHit hit;
                ++rays;
                if (!g.Intersect(Ray{from, d}, hit)) ++misses;
            }
        }
    }
    EXPECT_EQ(misses, 0) << "of " << rays;
    // Axis-aligned rays exactly through a vertex shared by four triangles and exactly along
    // the plane of a shared edge.
    SurfaceHit hit;
    EXPECT_TRUE(g.Intersect(Ray{Vec3(0, 0, 5), Vec3(0, 0, -1)}, hit));
    EXPECT_TRUE(g.Intersect(Ray{Vec3(0, 5, 0), Vec3(0, -1, 0)}, hit));
    EXPECT_TRUE(g.Intersect(Ray{Vec3(0, 0.3f, 5), Vec3(0, 0, -1)}, hit));
    EXPECT_TRUE(g.Intersect(Ray{Vec3(0.3f, 0, 5), Vec3(0, 0, -1)}, hit));
}

// A closed black mesh on a white background: no pixel inside the mesh's inscribed sphere's
// silhouette may show the background.
TEST(WatertightTest, NoPixelLeaksThroughAClosedMesh) {
    scene::Scene s;
    s.camera.eye = Vec3d(0.3, 0.2, 4);
    s.camera.lookAt = Vec3d(0.0);
    s.camera.verticalFovDegrees = 40;
    s.background = Vec3d(1.0);
    s.ambient = Vec3d(0.0);
    s.materials.push_back(Matte(0.0));
    s.meshes.push_back(Icosphere(3, 1.0, Vec3d(0.0)));
    const render::RenderSettings settings = Small(96, 96, 3);
    const image::Image image = Render(s, settings).image;
    ASSERT_EQ(NonFinitePixels(image), 0u);
    // The inscribed sphere of a 3-times subdivided octahedron has radius > 0.98; every pixel
    // whose whole footprint sees it must be black.
    const render::World world = Build(s);
    const render::Camera camera(world.camera, settings.width, settings.height);
    const Vec3 centre = Vec3(-s.camera.eye);
    int inside = 0, leaks = 0;
    for (int py = 0; py < settings.height; ++py) {
        for (int px = 0; px < settings.width; ++px) {
            bool covered = true;
            for (int c = 0; c < 4 && covered; ++c) {
                const Ray r = camera.GenerateRay(float(px) - 1.0f + 3.0f * float(c % 2),
                                                 float(py) - 1.0f + 3.0f * float(c / 2));
                const Vec3 closest = r.direction * glm::dot(centre, r.direction) - centre;
                covered = glm::length(closest) < 0.97f;
            }
            if (!covered) continue;
            ++inside;
            if (image.at(px, py).x != 0.0f) ++leaks;
        }
    }
    EXPECT_GT(inside, 1000);
    EXPECT_EQ(leaks, 0) << "of " << inside;
}

// ---- Degenerate triangles ---------------------------------------------------------------------

TEST(DegenerateTest, ZeroAreaTrianglesAreInvisibleAndHarmless) {
    scene::Scene s;
    s.camera.eye = Vec3d(0, 1, 4);
    s.camera.lookAt = Vec3d(0, 0.5, 0);
    s.materials.push_back(Matte(0.7, 0.1));
    s.planes.push_back(MakePlane(Vec3d(0.0), Vec3d(0, 1, 0), 0));
    s.spheres.push_back(MakeSphere(Vec3d(0, 0.6, 0), 0.6, 0));
    s.lights.push_back(PointLight(Vec3d(2, 3, 2), 1.0, 0.3));
    const image::Image clean = Render(s, Small(64, 48)).image;
    scene::Mesh junk;
    junk.name = "junk";
    junk.positions = {{-1, 0.5, 1},    {1, 0.5, 1},     {0, 0.5, 1},       // collinear
                      {0, 1, 1},       {0, 1, 1},       {0, 1, 1},         // one point three times
                      {0.5, 0.2, 0.5}, {0.5, 0.2, 0.5}, {0.9, 1.4, 0.5}};  // repeated vertex
    junk.indices = {0, 1, 2, 3, 4, 5, 6, 7, 8};
    s.meshes.push_back(junk);
    const image::Image withJunk = Render(s, Small(64, 48)).image;
    ASSERT_EQ(NonFinitePixels(withJunk), 0u);
    EXPECT_EQ(image::Compare(clean, withJunk)->differingPixels, 0u);
}

TEST(DegenerateTest, ARayInATrianglesPlaneMissesIt) {
    Geometry g;
    g.AddMesh({Vec3(-1, 0, -1), Vec3(1, 0, -1), Vec3(0, 0, 1)}, {}, {}, {0, 1, 2}, 0);
    g.Build();
    SurfaceHit hit;
    EXPECT_FALSE(g.Intersect(Ray{Vec3(-5, 0, 0), Vec3(1, 0, 0)}, hit));
    EXPECT_FALSE(g.Occluded(Ray{Vec3(-5, 0, 0), Vec3(1, 0, 0), 100.0f}));
}

TEST(DegenerateTest, CoplanarSurfacesGiveOneOfTheirColours) {
    // Two overlapping coplanar triangles of different materials lying in a plane of a third.
    scene::Scene s;
    s.camera.eye = Vec3d(0, 3, 3);
    s.camera.lookAt = Vec3d(0.0);
    s.ambient = Vec3d(1.0);
    s.materials = {Matte(0, 0.2), Matte(0, 0.5), Matte(0, 0.8)};
    s.planes.push_back(MakePlane(Vec3d(0.0), Vec3d(0, 1, 0), 0));
    s.meshes.push_back(Quad(Vec3d(-1, 0, -1), Vec3d(2, 0, 0), Vec3d(0, 0, 2), 1));
    s.meshes.push_back(Quad(Vec3d(-0.5, 0, -1.5), Vec3d(2, 0, 0), Vec3d(0, 0, 2), 2));
    const image::Image image = Render(s, Small(48, 48, 1)).image;
    ASSERT_EQ(NonFinitePixels(image), 0u);
    for (const Color& c : image.pixels) {
        const bool known = std::abs(c.x - 0.2f) < 1e-6f || std::abs(c.x - 0.5f) < 1e-6f ||
                           std::abs(c.x - 0.8f) < 1e-6f || c.x == 0.0f;
        EXPECT_TRUE(known) << c.x;
        if (!known) break;
    }
}

// ---- Camera inside a sphere ------------------------------------------------------------------

// A point light at the centre lights the inside at normal incidence everywhere: every pixel is
// exactly kd * I, at any scale.
TEST(InsideTest, CameraInsideALitSphereSeesEvenLight) {
    for (const double scale : {1e-4, 1.0, 1e6}) {
        scene::Scene s;
        s.camera.eye = Vec3d(0.3, -0.2, 0.4) * scale;
        s.camera.lookAt = Vec3d(1, 0.5, -1) * scale;
        s.camera.verticalFovDegrees = 90;
        s.ambient = Vec3d(0.0);
        s.materials.push_back(Matte(0.5));
        s.spheres.push_back(MakeSphere(Vec3d(0.0), 1.0 * scale, 0));
        s.lights.push_back(PointLight(Vec3d(0.0), 1.0));
        const image::Image image = Render(s, Small(32, 32)).image;
        ASSERT_EQ(NonFinitePixels(image), 0u);
        float lo = 1, hi = 0;
        for (const Color& c : image.pixels) {
            lo = std::min(lo, c.x);
            hi = std::max(hi, c.x);
        }
        EXPECT_NEAR(lo, 0.5f, 1e-4f) << "scale " << scale;
        EXPECT_NEAR(hi, 0.5f, 1e-4f) << "scale " << scale;
    }
}

// ---- Extreme exponents and lobes ---------------------------------------------------------------

// A light at the eye and a sphere straight ahead: the highlight of exponent 1e5 is a few pixels
// wide in a narrow view, and must be there, finite, and no brighter than ks * I.
TEST(ExponentTest, PhongExponentOfAHundredThousand) {
    for (const double exponent : {0.0, 1.0, 1e3, 1e5}) {
        scene::Scene s;
        s.camera.eye = Vec3d(0, 0, 5);
        s.camera.lookAt = Vec3d(0.0);
        s.camera.verticalFovDegrees = 1.0;
        s.ambient = Vec3d(0.0);
        scene::Material m = Matte(0.0);
        m.ks = Vec3d(1.0);
        m.phongExponent = exponent;
        s.materials.push_back(m);
        s.spheres.push_back(MakeSphere(Vec3d(0.0), 1.0, 0));
        s.lights.push_back(PointLight(Vec3d(0, 0, 5)));
        const image::Image image = Render(s, Small(64, 64, 2)).image;
        ASSERT_EQ(NonFinitePixels(image), 0u);
        const float centre = image.at(32, 32).x;
        EXPECT_GT(centre, 0.5f) << "exponent " << exponent;
        float hi = 0;
        for (const Color& c : image.pixels) hi = std::max(hi, c.x);
        EXPECT_LE(hi, 1.0f + 1e-5f);
        if (exponent >= 1e5) {
            EXPECT_LT(image.at(0, 0).x, 1e-3f);  // the highlight is narrow
        }
    }
}

// Gloss and translucency lobes from a near-mirror width of 1e-6 (exponent 2e12) to a width of
// 10 radians (exponent 0.02, nearly uniform): finite, and the narrow lobe matches the mirror.
TEST(ExponentTest, GlossAndTranslucencyLobesAtBothExtremes) {
    auto scene = [](double width) {
        scene::Scene s;
        s.camera.eye = Vec3d(0, 1.2, 4);
        s.camera.lookAt = Vec3d(0, 0.5, 0);
        s.background = Vec3d(0.3, 0.4, 0.5);
        s.materials.push_back(Matte(0.6, 0.1));
        scene::Material shiny = Matte(0.1);
        shiny.reflectivity = Vec3d(0.8);
        shiny.gloss = width;
        s.materials.push_back(shiny);
        scene::Material frosted = Matte(0.0);
        frosted.transparency = Vec3d(0.9);
        frosted.translucency = width;
        s.materials.push_back(frosted);
        s.planes.push_back(MakePlane(Vec3d(0.0), Vec3d(0, 1, 0), 0));
        s.spheres.push_back(MakeSphere(Vec3d(-0.7, 0.6, 0), 0.6, 1));
        s.spheres.push_back(MakeSphere(Vec3d(0.7, 0.6, 0), 0.6, 2));
        s.lights.push_back(PointLight(Vec3d(2, 4, 3)));
        return s;
    };
    const image::Image mirror = Render(scene(0.0), Small(48, 36)).image;
    const image::Image narrow = Render(scene(1e-6), Small(48, 36)).image;
    const image::Image wide = Render(scene(10.0), Small(48, 36)).image;
    EXPECT_EQ(NonFinitePixels(narrow), 0u);
    EXPECT_EQ(NonFinitePixels(wide), 0u);
    EXPECT_GT(Psnr(mirror, narrow), 40.0);
}

// ---- Index of refraction -----------------------------------------------------------------------

scene::Scene GlassSphereScene(double ior) {
    scene::Scene s;
    s.camera.eye = Vec3d(0, 1.0, 4);
    s.camera.lookAt = Vec3d(0, 0.5, 0);
    s.ambient = Vec3d(0.1);
    s.background = Vec3d(0.2, 0.3, 0.4);
    s.materials.push_back(Matte(0.7, 0.3));
    scene::Material clear = Matte(0.0);
    clear.transparency = Vec3d(1.0);
    clear.ior = ior;
    s.materials.push_back(clear);
    s.planes.push_back(MakePlane(Vec3d(0.0), Vec3d(0, 1, 0), 0));
    s.spheres.push_back(MakeSphere(Vec3d(0.2, 0.8, 0), 0.7, 1));
    s.lights.push_back(PointLight(Vec3d(2, 4, 3)));
    return s;
}

// Glass of index 1 bends nothing: the sphere vanishes. 1.0001 bends almost nothing.
TEST(IorTest, IndexOneIsInvisibleAndNearOneIsNearlySo) {
    scene::Scene without = GlassSphereScene(1.0);
    without.spheres.clear();
    const image::Image reference = Render(without, Small(64, 48)).image;
    const image::Image one = Render(GlassSphereScene(1.0), Small(64, 48)).image;
    const image::Image nearOne = Render(GlassSphereScene(1.0001), Small(64, 48)).image;
    ASSERT_EQ(NonFinitePixels(one), 0u);
    ASSERT_EQ(NonFinitePixels(nearOne), 0u);
    EXPECT_GT(Psnr(reference, one), 40.0);
    EXPECT_GT(Psnr(reference, nearOne), 35.0);
}

// Index 4 reflects totally inside beyond asin(1/4) = 14.5 degrees. (A ray that entered a
// sphere never reaches that angle at the exit, so the camera sits inside, off centre.) With
// nothing but a white background, no pixel may come out brighter than white: TIR moves the
// transmitted share to the reflection, it must not add to it; at depth 64 as well.
TEST(IorTest, TotalInternalReflectionKeepsEnergy) {
    for (const int depth : {8, 64}) {
        scene::Scene s;
        s.camera.eye = Vec3d(0.6, 0, 0);
        s.camera.lookAt = Vec3d(-1, 0.1, -0.4);  // past the centre: some rays escape
        s.camera.verticalFovDegrees = 90;
        s.background = Vec3d(1.0);
        s.ambient = Vec3d(0.0);
        scene::Material glass = Matte(0.0);
        glass.transparency = Vec3d(1.0);
        glass.ior = 4.0;
        s.materials.push_back(glass);
        s.spheres.push_back(MakeSphere(Vec3d(0.0), 1.0, 0));
        render::RenderSettings settings = Small(48, 48);
        settings.maxDepth = depth;
        settings.minContribution = 0;
        const render::RenderOutput out = Render(s, settings);
        ASSERT_EQ(NonFinitePixels(out.image), 0u);
        float hi = 0;
        for (const Color& c : out.image.pixels) hi = std::max(hi, c.x);
        EXPECT_LE(hi, 1.0f + 1e-4f) << "depth " << depth;
        EXPECT_GT(out.rays.refraction, 0u);
        // TIR happened: rays stayed inside for more bounces than enter-and-leave needs.
        if (depth == 64) {
            EXPECT_GT(out.rays.reflection, 3 * out.rays.refraction) << out.rays.reflection;
        }
    }
}

// ---- Lights ---------------------------------------------------------------------------------

// Seen from a point on the floor right under its centre, a light of radius R at distance D
// subtends a cone of cos(theta_max) = sqrt(1 - R^2 / D^2); uniform directions in that cone give
// a mean cosine of (1 + cos(theta_max)) / 2. Radius 0 is a point light (mean cosine 1); a
// radius of 0.999 D is a light far larger than the scene, filling nearly half the sky.
TEST(LightTest, RadiusZeroAndLargerThanTheScene) {
    for (const double radius : {0.0, 1.0, 999.0}) {
        scene::Scene s;
        s.camera.eye = Vec3d(0, 4, 0);
        s.camera.lookAt = Vec3d(0.0);
        s.camera.up = Vec3d(0, 0, -1);
        s.camera.verticalFovDegrees = 10;
        s.ambient = Vec3d(0.0);
        s.materials.push_back(Matte(1.0));
        s.planes.push_back(MakePlane(Vec3d(0.0), Vec3d(0, 1, 0), 0));
        s.lights.push_back(PointLight(Vec3d(0, 1000, 0), 1.0, radius));
        render::RenderSettings settings = Small(8, 8, 8);
        settings.lightSamples = 16;
        const image::Image image = Render(s, settings).image;
        ASSERT_EQ(NonFinitePixels(image), 0u);
        const double cosMax = std::sqrt(1.0 - radius * radius / 1e6);
        EXPECT_NEAR(image.at(4, 4).x, (1.0 + cosMax) / 2.0, 0.004) << "radius " << radius;
    }
}

TEST(LightTest, LightEnclosingTheSceneIsFinite) {
    scene::Scene s = GlassSphereScene(1.5);
    s.lights = {PointLight(Vec3d(0.0), 1.0, 100.0)};
    const image::Image image = Render(s, Small(48, 36)).image;
    ASSERT_EQ(NonFinitePixels(image), 0u);
}

// A light inside an opaque sphere lights nothing outside; inside a sphere of transparency 0.5
// it lights the world through it at half strength.
TEST(LightTest, LightInsideAnObject) {
    scene::Scene s;
    s.camera.eye = Vec3d(0, 4, 0);
    s.camera.lookAt = Vec3d(0.0);
    s.camera.up = Vec3d(0, 0, -1);
    s.ambient = Vec3d(0.0);
    s.materials.push_back(Matte(0.8));
    s.planes.push_back(MakePlane(Vec3d(0.0), Vec3d(0, 1, 0), 0));
    s.lights.push_back(PointLight(Vec3d(0.3, 6, 0.2)));  // behind the camera: the sphere is unseen
    const image::Image open = Render(s, Small(32, 32)).image;

    scene::Scene opaque = s;
    opaque.materials.push_back(Matte(0.5));
    opaque.spheres.push_back(MakeSphere(Vec3d(0, 6, 0), 0.5, 1));
    const image::Image dark = Render(opaque, Small(32, 32)).image;
    for (const Color& c : dark.pixels) ASSERT_EQ(c.x, 0.0f);

    scene::Scene tinted = opaque;
    tinted.materials[1].transparency = Vec3d(0.5);
    const image::Image half = Render(tinted, Small(32, 32)).image;
    ASSERT_EQ(NonFinitePixels(half), 0u);
    for (size_t i = 0; i < open.pixels.size(); ++i) {
        ASSERT_GT(open.pixels[i].x, 0.05f);
        ASSERT_NEAR(half.pixels[i].x / open.pixels[i].x, 0.5f, 1e-4f) << i;
    }
}

// ---- Depth limits ------------------------------------------------------------------------------

TEST(DepthTest, DepthZeroTracesNothing) {
    scene::Scene s = GlassSphereScene(1.5);
    render::RenderSettings settings = Small(16, 12);
    settings.maxDepth = 0;
    const render::RenderOutput out = Render(s, settings);
    EXPECT_EQ(out.rays.total(), 0u);
    for (const Color& c : out.image.pixels) ASSERT_EQ(c, Color(0.0f));
}

// Between two parallel mirrors every eye ray bounces until the depth limit: exactly
// (maxDepth - 1) reflection rays per camera ray, and a finite image.
TEST(DepthTest, DepthSixtyFourBetweenParallelMirrors) {
    scene::Scene s;
    s.camera.eye = Vec3d(0, 0, 0);
    s.camera.lookAt = Vec3d(1, -1, 0);
    s.camera.verticalFovDegrees = 20;
    s.ambient = Vec3d(0.5);
    scene::Material mirror = Matte(0.0, 0.01);
    mirror.reflectivity = Vec3d(1.0);
    s.materials.push_back(mirror);
    s.planes.push_back(MakePlane(Vec3d(0, -1, 0), Vec3d(0, 1, 0), 0));
    s.planes.push_back(MakePlane(Vec3d(0, 1, 0), Vec3d(0, -1, 0), 0));
    render::RenderSettings settings = Small(16, 12);
    settings.maxDepth = 64;
    settings.minContribution = 0;
    const render::RenderOutput out = Render(s, settings);
    ASSERT_EQ(NonFinitePixels(out.image), 0u);
    EXPECT_EQ(out.rays.reflection, 63u * out.rays.camera);
    // Each of the 64 hits adds ka * Ia = 0.005: the sum is exact to float rounding.
    EXPECT_NEAR(out.image.at(8, 6).x, 64 * 0.005f, 1e-4f);
}

// ---- Textures ---------------------------------------------------------------------------------

TEST(TextureTest, OnePixelTextureAndUvFarOutside) {
    const render::Texture one = render::Texture::FromTexels(1, 1, {Color(0.25f, 0.5f, 0.75f)});
    const render::Texture two =
        render::Texture::FromTexels(2, 2, {Color(0.1f), Color(0.9f), Color(0.4f), Color(0.6f)});
    for (const render::TextureWrap wrap :
         {render::TextureWrap::kRepeat, render::TextureWrap::kClamp}) {
        for (const float u : {0.0f, 0.5f, 1.0f, -0.25f, 3.7e7f, -1e9f, 1e30f, -3e38f}) {
            for (const float v : {0.0f, 0.999f, 1e9f, -5e20f}) {
                EXPECT_EQ(one.Lookup(Vec2(u, v), wrap), Color(0.25f, 0.5f, 0.75f)) << u << " " << v;
                const Color c = two.Lookup(Vec2(u, v), wrap);
                EXPECT_TRUE(c.x >= 0.1f - 1e-6f && c.x <= 0.9f + 1e-6f)
                    << u << " " << v << " " << c.x;
            }
        }
    }
}

// A textured floor whose uv reach 1e8 near the horizon: finite, within the texture's range.
TEST(TextureTest, HugeUvOnAFloorStayInRange) {
    scene::Scene s;
    s.camera.eye = Vec3d(0, 1, 0);
    s.camera.lookAt = Vec3d(0, 0.9, -5);
    s.ambient = Vec3d(1.0);
    s.background = Vec3d(0.5);
    s.materials.push_back(Matte(0.0, 1.0));
    s.planes.push_back(MakePlane(Vec3d(0.0), Vec3d(0, 1, 0), 0));
    render::World world = Build(s);
    world.textures.push_back(
        render::Texture::FromTexels(2, 2, {Color(0.1f), Color(0.9f), Color(0.4f), Color(0.6f)}));
    world.materials[0].texture = 0;
    world.materials[0].textureScale = Vec2(1e6f, 1e6f);
    world.materials[0].textureOffset = Vec2(-3e7f, 2e7f);
    const image::Image image = render::RenderLocal(world, Small(48, 36), 2).image;
    ASSERT_EQ(NonFinitePixels(image), 0u);
    for (const Color& c : image.pixels) {
        ASSERT_GE(c.x, 0.1f - 1e-5f);
        ASSERT_LE(c.x, 0.9f + 1e-5f);
    }
}

}  // namespace
}  // namespace rayfarm::stability
