// The same scene at every scale floats allow, and far from the origin, must render the same
// image; and a lit surface must never shadow itself (acne). Offsets that are a fixed epsilon
// fail both: too large at 1e-4 (light leaks, objects thinner than it vanish), too small at 1e6
// (every surface shadows itself).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "common/render/camera.h"
#include "common/render/sampler.h"
#include "tests/stability/stability_util.h"

namespace rayfarm::stability {
namespace {

// Every length of the scene multiplied by s about the world origin, then moved by `offset`.
// Normals, colours and angles stay; texture scales (world units per repeat) follow the lengths.
scene::Scene Transformed(scene::Scene s, double scale, const Vec3d& offset = Vec3d(0.0)) {
    auto point = [&](Vec3d& p) { p = p * scale + offset; };
    point(s.camera.eye);
    point(s.camera.lookAt);
    for (scene::Light& l : s.lights) {
        point(l.center);
        l.radius *= scale;
    }
    for (scene::Sphere& sp : s.spheres) {
        point(sp.center);
        sp.radius *= scale;
    }
    for (scene::Plane& p : s.planes) point(p.point);
    for (scene::Mesh& m : s.meshes) {
        for (Vec3d& p : m.positions) point(p);
    }
    for (scene::Cone& c : s.cones) {
        point(c.base);
        point(c.apex);
        c.baseRadius *= scale;
        c.apexRadius *= scale;
    }
    for (scene::Material& m : s.materials) {
        if (m.texture) m.texture->scale /= scale;
    }
    return s;
}

// Every feature that casts a secondary ray from a surface: shadows from a point and a soft
// light, mirror and glossy reflection, refraction through glass, triangles, a cone.
scene::Scene RichScene() {
    scene::Scene s;
    s.camera.eye = Vec3d(0, 1.6, 6);
    s.camera.lookAt = Vec3d(0, 0.6, 0);
    s.camera.verticalFovDegrees = 45;
    s.background = Vec3d(0.2, 0.25, 0.3);
    s.ambient = Vec3d(0.05);
    s.materials.push_back(Matte(0.8, 0.2));  // 0 floor
    scene::Material mirror = Matte(0.05);
    mirror.reflectivity = Vec3d(0.85);
    mirror.ks = Vec3d(0.5);
    mirror.phongExponent = 200;
    s.materials.push_back(mirror);  // 1
    scene::Material glass = Matte(0.02);
    glass.transparency = Vec3d(0.9);
    glass.ior = 1.5;
    glass.reflectivity = Vec3d(0.05);
    s.materials.push_back(glass);  // 2
    scene::Material gloss = Matte(0.5, 0.1);
    gloss.kd = Vec3d(0.6, 0.1, 0.1);
    gloss.reflectivity = Vec3d(0.3);
    gloss.gloss = 0.1;
    s.materials.push_back(gloss);  // 3
    s.planes.push_back(MakePlane(Vec3d(0, 0, 0), Vec3d(0, 1, 0), 0));
    s.spheres.push_back(MakeSphere(Vec3d(-1.4, 0.7, -0.3), 0.7, 1));
    s.spheres.push_back(MakeSphere(Vec3d(0.3, 0.5, 1.0), 0.5, 2));
    s.spheres.push_back(MakeSphere(Vec3d(1.5, 0.6, -0.8), 0.6, 3));
    s.meshes.push_back(Quad(Vec3d(-3, 0, -2.5), Vec3d(6, 0, 0), Vec3d(0, 2.5, 0), 0));
    scene::Cone cone;
    cone.base = Vec3d(0.2, 0, -1.5);
    cone.apex = Vec3d(0.2, 1.2, -1.5);
    cone.baseRadius = 0.35;
    cone.apexRadius = 0.1;
    s.cones.push_back(cone);
    s.lights.push_back(PointLight(Vec3d(-3, 4, 3), 0.7));
    s.lights.push_back(PointLight(Vec3d(3, 3, 2), 0.5, 0.6));
    return s;
}

render::RenderSettings ScaleSettings() {
    render::RenderSettings settings = Small(64, 48, 2);
    settings.lightSamples = 2;
    return settings;
}

// gtest names allow letters, digits and '_' only: 1e-4 is "scale_1em4".
std::string ScaleName(const ::testing::TestParamInfo<double>& info) {
    const int exponent = int(std::lround(std::log10(info.param)));
    return "scale_1e" + std::string(exponent < 0 ? "m" : "") + std::to_string(std::abs(exponent));
}

class ScaleTest : public ::testing::TestWithParam<double> {};

TEST_P(ScaleTest, ImageMatchesTheUnitScaleOne) {
    static const image::Image unit = Render(RichScene(), ScaleSettings()).image;
    const image::Image scaled = Render(Transformed(RichScene(), GetParam()), ScaleSettings()).image;
    EXPECT_EQ(NonFinitePixels(scaled), 0u);
    EXPECT_GT(Psnr(unit, scaled), 40.0) << "scale " << GetParam();
}

// Adaptive sampling decides from each pixel's own samples (adaptive_sampling.h): those are
// the same colours at any scale, so its image must hold as the uniform one does, and a pixel
// whose decision flips on rounding moves by noise only.
TEST_P(ScaleTest, TheAdaptiveImageMatchesTheUnitScaleOneToo) {
    render::RenderSettings settings = ScaleSettings();
    settings.adaptive = render::AdaptiveSampling{};
    static const image::Image unit = Render(RichScene(), settings).image;
    const image::Image scaled = Render(Transformed(RichScene(), GetParam()), settings).image;
    EXPECT_EQ(NonFinitePixels(scaled), 0u);
    EXPECT_GT(Psnr(unit, scaled), 40.0) << "scale " << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Scales, ScaleTest, ::testing::Values(1e-4, 1e-2, 1e2, 1e4, 1e6),
                         ScaleName);

TEST(TranslationTest, SceneAMillionUnitsAwayMatchesTheOneAtTheOrigin) {
    const image::Image origin = Render(RichScene(), ScaleSettings()).image;
    for (const Vec3d& offset : {Vec3d(1e6, 0, 0), Vec3d(1e6, -1e6, 1e6), Vec3d(0, 0, -1e6)}) {
        const image::Image far =
            Render(Transformed(RichScene(), 1.0, offset), ScaleSettings()).image;
        EXPECT_GT(Psnr(origin, far), 40.0) << offset.x << " " << offset.y << " " << offset.z;
    }
}

// ---- Acne -----------------------------------------------------------------------------------
//
// A floor, a wall of two triangles and a sphere under one point light; the only shadow in the
// scene is the sphere's. Each pixel is rendered with one camera sample and the box filter, so
// its value is exactly the radiance along one camera ray, which we rebuild here (same camera,
// same jitter) and trace again in double precision against the analytic shapes. A pixel the
// analytic tracer sees lit (N.L >= kMinCosine, not in the sphere's shadow) that renders at less
// than half its analytic value is acne. Pixels within a hair of a silhouette or of the
// shadow's edge are left out: there the float and double answers may rightly differ.

struct AcneScene {
    scene::Scene scene;
    Vec3d sphereCenter;
    double sphereRadius = 0;
    double wallZ = 0, wallX0 = 0, wallX1 = 0, wallY1 = 0;
    Vec3d light;
};

AcneScene MakeAcneScene(double scale, const Vec3d& offset) {
    AcneScene a;
    scene::Scene& s = a.scene;
    s.camera.eye = Vec3d(0, 1.5, 6);
    s.camera.lookAt = Vec3d(0, 0.5, 0);
    s.camera.verticalFovDegrees = 50;
    s.ambient = Vec3d(0.0);
    s.background = Vec3d(0.0);
    s.materials.push_back(Matte(1.0));
    s.planes.push_back(MakePlane(Vec3d(0, 0, 0), Vec3d(0, 1, 0), 0));
    s.spheres.push_back(MakeSphere(Vec3d(0, 1, 0), 1, 0));
    s.meshes.push_back(Quad(Vec3d(-4, 0, -3), Vec3d(8, 0, 0), Vec3d(0, 3, 0), 0));
    // Low and to the side: grazing light over much of the floor, where acne shows first.
    s.lights.push_back(PointLight(Vec3d(2.5, 1.0, 2.5)));
    a.scene = Transformed(s, scale, offset);
    // The analytic shapes in render space (eye at the origin), as BuildWorld places them.
    const Vec3d eye = a.scene.camera.eye;
    a.sphereCenter = a.scene.spheres[0].center - eye;
    a.sphereRadius = a.scene.spheres[0].radius;
    const scene::Mesh& wall = a.scene.meshes[0];
    a.wallZ = wall.positions[0].z - eye.z;
    a.wallX0 = wall.positions[0].x - eye.x;
    a.wallX1 = wall.positions[1].x - eye.x;
    a.wallY1 = wall.positions[2].y - eye.y;
    a.light = a.scene.lights[0].center - eye;
    return a;
}

struct AnalyticHit {
    Vec3d p, n;
    bool nearEdge = false;  // the ray passes within a hair of a silhouette
};

std::optional<AnalyticHit> TraceAnalytic(const AcneScene& a, const Vec3d& floorPoint,
                                         const Vec3d& d) {
    const double r = a.sphereRadius;
    double best = std::numeric_limits<double>::infinity();
    AnalyticHit hit;
    // Sphere (the ray starts outside it).
    const Vec3d f = -a.sphereCenter;
    const double b = glm::dot(f, d);
    const Vec3d closest = f - b * d;
    const double miss2 = glm::dot(closest, closest);
    const bool nearSphereEdge = std::abs(std::sqrt(miss2) - r) < 1e-3 * r;
    if (miss2 < r * r) {
        const double t = -b - std::sqrt(r * r - miss2);
        if (t > 0 && t < best) {
            best = t;
            hit.p = t * d;
            hit.n = glm::normalize(hit.p - a.sphereCenter);
        }
    }
    // Floor y = floorPoint.y, facing up.
    if (d.y != 0) {
        const double t = (floorPoint.y) / d.y;
        if (t > 0 && t < best) {
            best = t;
            hit.p = t * d;
            hit.n = Vec3d(0, 1, 0);
        }
    }
    // Wall z = wallZ within its rectangle, facing +z.
    bool nearWallEdge = false;
    if (d.z != 0) {
        const double t = a.wallZ / d.z;
        const Vec3d p = t * d;
        const double eps = 1e-3 * (a.wallX1 - a.wallX0);
        nearWallEdge = std::abs(p.x - a.wallX0) < eps || std::abs(p.x - a.wallX1) < eps ||
                       std::abs(p.y - a.wallY1) < eps || std::abs(p.y - floorPoint.y) < eps;
        if (t > 0 && t < best && p.x > a.wallX0 && p.x < a.wallX1 && p.y > floorPoint.y &&
            p.y < a.wallY1) {
            best = t;
            hit.p = p;
            hit.n = Vec3d(0, 0, 1);
        }
    }
    if (!std::isfinite(best)) return std::nullopt;
    hit.nearEdge = nearSphereEdge || nearWallEdge;
    return hit;
}

struct AcneCount {
    int lit = 0;        // pixels the analytic tracer sees lit, away from edges
    int acne = 0;       // of those, pixels that render as shadowed
    std::string first;  // the first acne pixel, for the failure message
};

AcneCount CountAcne(double scale, const Vec3d& offset) {
    constexpr double kMinCosine = 1e-3;
    const AcneScene a = MakeAcneScene(scale, offset);
    render::RenderSettings settings = Small(96, 72, 1);
    settings.filter = render::FilterKind::kBox;
    const render::World world = Build(a.scene);
    const image::Image image = render::RenderLocal(world, settings, 2).image;
    const render::Camera camera(world.camera, settings.width, settings.height);
    const Vec3d floorPoint = a.scene.planes[0].point - a.scene.camera.eye;

    AcneCount count;
    for (int py = 0; py < settings.height; ++py) {
        for (int px = 0; px < settings.width; ++px) {
            const render::StratifiedSampler sampler(settings.seed, px, py, 0, 1);
            const Vec2 jitter = sampler.PixelJitter();
            const Ray ray = camera.GenerateRay(float(px) + jitter.x, float(py) + jitter.y);
            const Vec3d d = glm::normalize(Vec3d(ray.direction));
            const std::optional<AnalyticHit> hit = TraceAnalytic(a, floorPoint, d);
            if (!hit || hit->nearEdge) continue;
            const Vec3d toLight = a.light - hit->p;
            const Vec3d l = glm::normalize(toLight);
            const double cosine = glm::dot(hit->n, l);
            if (cosine < kMinCosine) continue;
            // The sphere's shadow, with a margin at its edge; the floor shadows nothing (the light
            // is above it), the wall only the floor behind it, seen past its sides.
            const Vec3d f = hit->p - a.sphereCenter;
            const double b = glm::dot(f, l);
            const double miss = glm::length(f - b * l);
            const double r = a.sphereRadius;
            const bool towardsSphere = b < 0 && glm::length(f) > r * (1 + 1e-6);
            if (towardsSphere && miss < r * 1.01) continue;  // in the shadow or at its edge
            // Floor beyond the wall's sides, behind it, lies in the wall's shadow.
            if ((hit->p.z - a.wallZ) * (a.light.z - a.wallZ) < 0) {
                const Vec3d c = hit->p + toLight * ((a.wallZ - hit->p.z) / toLight.z);
                const double margin = 0.01 * (a.wallX1 - a.wallX0);
                if (c.x > a.wallX0 - margin && c.x < a.wallX1 + margin &&
                    c.y > floorPoint.y - margin && c.y < a.wallY1 + margin) {
                    continue;
                }
            }
            ++count.lit;
            const float rendered = image.at(px, py).x;
            if (!(rendered >= 0.5 * cosine)) {
                if (count.acne++ == 0) {
                    count.first = "pixel (" + std::to_string(px) + ", " + std::to_string(py) +
                                  ") renders " + std::to_string(rendered) + ", expected " +
                                  std::to_string(cosine);
                }
            }
        }
    }
    return count;
}

class AcneTest : public ::testing::TestWithParam<double> {};

TEST_P(AcneTest, LitSurfacesNeverShadowThemselves) {
    const AcneCount c = CountAcne(GetParam(), Vec3d(0.0));
    EXPECT_GT(c.lit, 3000);  // the metric must have something to measure
    EXPECT_EQ(c.acne, 0) << "of " << c.lit << " lit pixels at scale " << GetParam() << "; "
                         << c.first;
}

INSTANTIATE_TEST_SUITE_P(Scales, AcneTest, ::testing::Values(1e-4, 1e-2, 1.0, 1e2, 1e4, 1e6),
                         ScaleName);

TEST(AcneTest, NoneAMillionUnitsFromTheOrigin) {
    const AcneCount c = CountAcne(1.0, Vec3d(1e6, 1e6, -1e6));
    EXPECT_GT(c.lit, 3000);
    EXPECT_EQ(c.acne, 0) << "of " << c.lit << " lit pixels; " << c.first;
}

}  // namespace
}  // namespace rayfarm::stability
