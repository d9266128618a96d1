#pragma once

#include <cstdint>
#include <type_traits>
#include <vector>

#include "common/render/camera.h"
#include "common/render/ray_observer.h"
#include "common/render/ray_tree.h"
#include "common/render/sampler.h"
#include "common/render/settings.h"
#include "common/render/tile.h"
#include "common/render/world.h"

namespace rayfarm::render {

// Whitted-style recursive ray tracing with the Phong illumination model, made stochastic in
// Cook's sense (soft shadows from spherical lights, glossy reflection, translucency):
//   texture * (ka*Ia + sum Ip*kd*(N.L)) + sum Ip*ks*(N.H)^n + kr*L_reflected + kt*L_refracted
// A scene pays only for the features it uses: point lights fire one shadow ray, gloss and
// translucency 0 trace exact mirror and refraction rays, shadows are any-hit queries and only
// the shadow rays that meet transparent surfaces walk through them.
// Not thread-safe: one per thread (it keeps a shadow cache, which changes only speed).
//
// `Observer` is told of every ray traced (ray_observer.h): `rayfarm trace` prints a sample's
// ray tree from the very code that renders it, so the two cannot drift apart. The renderer's
// Integrator has no observer, and its code is what it was without one.
template <typename Observer>
class IntegratorOf {
public:
    // `observer` is required with an Observer, and unused without one.
    IntegratorOf(const World& world, const RenderSettings& settings, Observer* observer = nullptr);

    // The radiance of each camera sample of pixel (px, py) into radiance[0 .. n*n - 1], in
    // the order of their sub-pixel cells (row-major). Each is a pure function of the pixel,
    // the sample, the pass and the settings: finite, never NaN. Pass 0 is the pixel's one grid
    // of a uniform render; an adaptive render's further passes are fresh grids of the pixel's
    // own stream (adaptive_sampling.h).
    void SamplePixel(int px, int py, Color* radiance, RayCounts& rays, int pass = 0) const;

private:
    static constexpr bool kObserved = !std::is_same_v<Observer, NoRayObserver>;

    Color Trace(const Ray& ray, int depth, Color weight, uint64_t path,
                const StratifiedSampler& sampler, RayCounts& rays) const;
    Color Shade(const Ray& ray, const SurfaceHit& hit, int depth, Color weight, uint64_t path,
                const StratifiedSampler& sampler, RayCounts& rays) const;
    // Adds light `li`'s Phong terms at the hit, Ip (N.L) and Ip (N.H)^n (before kd and ks),
    // to diffuse and specular: one shadow ray for a point light, settings' lightSamples over
    // a spherical one. `lit` is the normal the light falls on.
    void GatherLight(uint32_t li, const SurfaceHit& hit, const Vec3& lit, const Vec3& toViewer,
                     const MaterialData& m, int depth, uint64_t path,
                     const StratifiedSampler& sampler, RayCounts& rays, Color& diffuse,
                     Color& specular) const;
    // Adds kr * L_reflected + kt * L_refracted to `color`, tracing the rays whose weight is
    // worth it. ngFacing and nsFacing are the normals turned towards the viewer.
    void AddReflectionAndRefraction(const Ray& ray, const SurfaceHit& hit, const MaterialData& m,
                                    bool frontFace, const Vec3& ngFacing, const Vec3& nsFacing,
                                    int depth, Color weight, uint64_t path,
                                    const StratifiedSampler& sampler, RayCounts& rays,
                                    Color& color) const;
    // Fraction of light passing from `origin` along `direction` for `distance`; 0 or 1 in an
    // opaque scene, attenuated by each transparent surface crossed otherwise.
    // `occluder` is the shadow cache entry of the light and depth (Geometry::Occluded).
    Color Transmittance(const Vec3& origin, const Vec3& direction, float distance,
                        uint32_t& occluder, RayCounts& rays) const;

    const World& world_;
    RenderSettings settings_;
    Camera camera_;
    int maxDepth_;
    // Whether hits need texture coordinates: only if some material has a texture.
    Geometry::HitUv hitUv_;
    // What last blocked each point light's shadow rays at each depth, tried first by the next
    // one (neighbouring samples are mostly blocked by the same primitive), and forgotten when a
    // ray gets through. Only the time to the answer depends on it, so the order tiles and
    // samples come in cannot change an image.
    mutable std::vector<uint32_t> occluders_;
    // The camera rays of the pixel being sampled, made before any is traced.
    mutable std::vector<Ray> cameraRays_;
    mutable std::vector<SurfaceHit> cameraHits_;
    mutable std::vector<uint8_t> cameraHitFound_;
    Observer* observer_;
};

using Integrator = IntegratorOf<NoRayObserver>;
extern template class IntegratorOf<NoRayObserver>;
extern template class IntegratorOf<RayTree>;

}  // namespace rayfarm::render
