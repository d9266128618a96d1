#pragma once

// Shared pieces of the numerical-stability suite: scenes built in code, small renders, and
// checks every case makes (every pixel finite).

#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "common/image/compare.h"
#include "common/render/local_renderer.h"
#include "common/scene/build_world.h"
#include "common/scene/scene.h"

namespace rayfarm::stability {

inline scene::Material Matte(double kd, double ka = 0.0) {
    scene::Material m;
    m.ka = Vec3d(ka);
    m.kd = Vec3d(kd);
    m.ks = Vec3d(0.0);
    return m;
}

inline scene::Light PointLight(const Vec3d& center, double intensity = 1.0, double radius = 0.0) {
    scene::Light l;
    l.center = center;
    l.radius = radius;
    l.intensity = Vec3d(intensity);
    return l;
}

inline scene::Sphere MakeSphere(const Vec3d& center, double radius, uint32_t material) {
    scene::Sphere s;
    s.center = center;
    s.radius = radius;
    s.material = material;
    return s;
}

inline scene::Plane MakePlane(const Vec3d& point, const Vec3d& normal, uint32_t material) {
    scene::Plane p;
    p.point = point;
    p.normal = glm::normalize(normal);
    p.material = material;
    return p;
}

// Two triangles spanning the parallelogram corner, corner + a, corner + a + b, corner + b.
inline scene::Mesh Quad(const Vec3d& corner, const Vec3d& a, const Vec3d& b, uint32_t material) {
    scene::Mesh m;
    m.name = "quad";
    m.positions = {corner, corner + a, corner + a + b, corner + b};
    m.indices = {0, 1, 2, 0, 2, 3};
    m.material = material;
    return m;
}

inline render::World Build(const scene::Scene& s) {
    scene::MemoryFileSource files({});
    Expected<render::World> world = scene::BuildWorld(s, files);
    RAYFARM_CHECK(world.ok());
    return std::move(*world);
}

inline render::RenderSettings Small(int w, int h, int n = 2) {
    render::RenderSettings settings;
    settings.width = w;
    settings.height = h;
    settings.samplesPerAxis = n;
    // One tile per image: the tile size never changes the image, and a single tile sidesteps
    // the band assembly of multi-tile Gaussian renders (see the trade report: at HEAD the
    // assembler needs samples of interior pixels it was never sent, CHECK in BandSample).
    settings.tileSize = 4096;
    return settings;
}

inline render::RenderOutput Render(const scene::Scene& s, const render::RenderSettings& settings) {
    const render::World world = Build(s);
    return render::RenderLocal(world, settings, 2);
}

// Counts pixels with a NaN or infinite channel.
inline size_t NonFinitePixels(const image::Image& image) {
    size_t bad = 0;
    for (const Color& c : image.pixels) {
        if (!(std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z))) ++bad;
    }
    return bad;
}

inline double Psnr(const image::Image& a, const image::Image& b) {
    Expected<image::Comparison> c = image::Compare(a, b);
    RAYFARM_CHECK(c.ok());
    return c->psnr;
}

}  // namespace rayfarm::stability
