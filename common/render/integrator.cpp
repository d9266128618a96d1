#include "common/render/integrator.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "common/geometry/constants.h"
#include "common/geometry/frame.h"
#include "common/render/decision.h"
#include "common/render/lobe.h"
#include "common/render/optics.h"
#include "common/render/ray_bounds.h"
#include "common/render/ray_offset.h"

namespace rayfarm::render {
namespace {

// Random decisions along a ray tree are named by the path that led to them (a hash of the
// branches taken from the camera) and what they decide (decision.h).
enum class Branch : uint64_t { kReflection = 1, kRefraction = 2 };

constexpr uint64_t kCameraPath = 0x63616d657261ULL;  // "camera"

uint64_t DecisionId(uint64_t path, Decision decision, uint32_t index = 0) {
    return util::HashCombine(path, (uint64_t(decision) << 32) | index);
}
uint64_t ChildPath(uint64_t path, Branch branch) {
    return util::HashCombine(path, uint64_t(branch));
}

float MaxComponent(const Color& c) { return std::max(c.x, std::max(c.y, c.z)); }

bool IsFinite(const Color& c) {
    return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z);
}

// What an observer is told a child ray is (ray_observer.h).
RayKind ReflectedKind(const MaterialData& m) {
    return m.gloss > 0.0f ? RayKind::kGloss : RayKind::kReflection;
}
RayKind TransmittedKind(const MaterialData& m) {
    return m.translucency > 0.0f ? RayKind::kTranslucency : RayKind::kRefraction;
}

// Tells an observer of a ray whose nearest hit (or its absence) was found with another's.
template <typename Observer>
void ReportFoundRay(Observer& observer, RayKind kind, int depth, const Ray& ray,
                    const Color& weight, bool found, const SurfaceHit& hit) {
    observer.OpenRay(kind, depth, ray, weight);
    if (found) {
        observer.RayHit(hit);
    } else {
        observer.RayMissed();
    }
}

}  // namespace

template <typename Observer>
IntegratorOf<Observer>::IntegratorOf(const World& world, const RenderSettings& settings,
                                     Observer* observer)
    : world_(world),
      settings_(settings),
      camera_(world.camera, settings.width, settings.height),
      maxDepth_(settings.maxDepth),
      hitUv_(std::any_of(world.materials.begin(), world.materials.end(),
                         [](const MaterialData& m) { return m.texture >= 0; })
                 ? Geometry::HitUv::kFill
                 : Geometry::HitUv::kSkip),
      occluders_(world.lights.size() * size_t(std::max(settings.maxDepth, 0) + 1),
                 Geometry::kNoOccluder),
      cameraRays_(size_t(settings.samplesPerAxis) * size_t(settings.samplesPerAxis)),
      cameraHits_(cameraRays_.size()),
      cameraHitFound_(cameraRays_.size()),
      observer_(observer) {
    if constexpr (kObserved) RAYFARM_CHECK(observer_ != nullptr);
}

template <typename Observer>
void IntegratorOf<Observer>::SamplePixel(int px, int py, Color* radiance, RayCounts& rays,
                                         int pass) const {
    const int n = settings_.samplesPerAxis;
    const int count = n * n;
    if (maxDepth_ < 1) {  // no eye ray at all
        std::fill(radiance, radiance + count, Color(0.0f));
        return;
    }
    const uint64_t pixelHash = util::PixelHash(settings_.seed, uint32_t(px), uint32_t(py));
    const float cell = 1.0f / float(n);
    // Every camera ray of the pixel first. They do not depend on each other, so their hashes,
    // divisions and square roots overlap; made one before each trace, each waited alone.
    for (int s = 0; s < count; ++s) {
        const Vec2 jitter = StratifiedSampler(pixelHash, s, n, pass).PixelJitter();
        const int column = s % n;  // of the sample's cell in the pixel's n x n grid
        const int row = s / n;
        const float filmX = float(px) + (float(column) + jitter.x) * cell;
        const float filmY = float(py) + (float(row) + jitter.y) * cell;
        cameraRays_[size_t(s)] = camera_.GenerateRay(filmX, filmY);
    }
    // Their nearest hits two at a time, with interleaved traversals, then each one shaded.
    for (size_t a = 0; a < size_t(count); a += 2) {
        const size_t b = a + 1;
        if (b == size_t(count)) {  // the odd one out (N odd)
            cameraHitFound_[a] = world_.geometry.Intersect(cameraRays_[a], cameraHits_[a], hitUv_);
            break;
        }
        bool anyA, anyB;
        world_.geometry.IntersectPair(cameraRays_[a], cameraHits_[a], anyA, cameraRays_[b],
                                      cameraHits_[b], anyB, hitUv_);
        cameraHitFound_[a] = anyA;
        cameraHitFound_[b] = anyB;
    }
    for (int s = 0; s < count; ++s) {
        ++rays.camera;
        if constexpr (kObserved) {
            observer_->BeginSample(s);
            ReportFoundRay(*observer_, RayKind::kCamera, 1, cameraRays_[size_t(s)], Color(1.0f),
                           cameraHitFound_[size_t(s)] != 0, cameraHits_[size_t(s)]);
        }
        const Color c = cameraHitFound_[size_t(s)]
                            ? Shade(cameraRays_[size_t(s)], cameraHits_[size_t(s)], 1, Color(1.0f),
                                    kCameraPath, StratifiedSampler(pixelHash, s, n, pass), rays)
                            : world_.background;
        // A last line of defence: the image must never hold NaN or Inf, whatever the input.
        radiance[s] = IsFinite(c) ? c : Color(0.0f);
        if constexpr (kObserved) {
            observer_->CloseRay(c);
            observer_->EndSample(c, radiance[s]);
        }
    }
}

template <typename Observer>
Color IntegratorOf<Observer>::Trace(const Ray& ray, int depth, Color weight, uint64_t path,
                                    const StratifiedSampler& sampler, RayCounts& rays) const {
    SurfaceHit hit;
    if (!world_.geometry.Intersect(ray, hit, hitUv_)) {
        if constexpr (kObserved) observer_->RayMissed();
        return world_.background;
    }
    if constexpr (kObserved) observer_->RayHit(hit);
    return Shade(ray, hit, depth, weight, path, sampler, rays);
}

template <typename Observer>
Color IntegratorOf<Observer>::Transmittance(const Vec3& origin, const Vec3& direction,
                                            float distance, uint32_t& occluder,
                                            RayCounts& rays) const {
    Ray ray{origin, direction, distance};
    ++rays.shadow;
    // Any opaque surface on the way blocks the light, whatever lies before it; one any-hit
    // query answers that, and whether see-through surfaces lie on the way at all.
    switch (world_.geometry.ShadowOf(ray, occluder)) {
        case Geometry::Shadow::kBlocked:
            return Color(0.0f);
        case Geometry::Shadow::kOpen:
            return Color(1.0f);
        case Geometry::Shadow::kSeeThrough:
            break;
    }

    // Lighter shadows: each crossing of a see-through surface filters the light.
    constexpr int kMaxCrossings = kMaxShadowCrossings;  // ray_bounds.h counts on it
    Color transmittance(1.0f);
    if (world_.seeThrough.SpheresOnly()) {
        // A sphere's crossings are its roots on this one segment, all found by one query and
        // taken nearest first: the walk's crossings in the walk's order, without a query, a
        // surface and a new origin for each (on SPD mount's four glass spheres the walk was
        // 17% of the render; bench/NOTES.md, change 33). Exact where the walk is not: its
        // step past a crossing can pass over a surface just beyond, as where two spheres
        // touch (mount: 12 pixels in 262144 differ, by at most 1/255).
        std::array<Geometry::Crossing, kMaxCrossings> crossings;
        const size_t count = world_.seeThrough.SphereCrossings(ray, crossings);
        for (size_t i = 0; i < count; ++i) {
            transmittance *= world_.materials[crossings[i].material].transparency;
            if (MaxComponent(transmittance) <= 0.0f) return Color(0.0f);
        }
        rays.shadow += count;  // the segments between crossings, as the walk counts them
        return transmittance;
    }
    // Other shapes: walk from crossing to crossing. A mesh's ray through an edge hits both
    // triangles at one t; stepping past the first crossing counts that edge once.
    for (int crossing = 0; crossing < kMaxCrossings; ++crossing) {
        SurfaceHit hit;  // only its material and surface; transparency is never textured
        if (!world_.seeThrough.Intersect(ray, hit, Geometry::HitUv::kSkip)) return transmittance;
        const MaterialData& m = world_.materials[hit.material];
        transmittance *= m.transparency;
        if (MaxComponent(transmittance) <= 0.0f) return Color(0.0f);
        ray.origin = OffsetRayOrigin(hit.position, hit.geometricNormal, direction);
        ray.tMax = distance - glm::length(ray.origin - origin);
        if (!(ray.tMax > 0.0f)) return transmittance;
        ++rays.shadow;
    }
    return transmittance;
}

namespace {

// A surface's normals turned towards the viewer (for mirror and refraction geometry), and the
// one its light falls on.
struct FacingNormals {
    bool frontFace;  // the viewer is on the side the geometric normal points to
    Vec3 geometric;
    Vec3 shading;
    Vec3 lit;  // a one-sided material is lit on its front side only
};

FacingNormals FaceViewer(const SurfaceHit& hit, const Vec3& toViewer, bool twoSided) {
    FacingNormals n;
    n.frontFace = glm::dot(toViewer, hit.geometricNormal) >= 0.0f;
    n.geometric = n.frontFace ? hit.geometricNormal : -hit.geometricNormal;
    n.shading = n.frontFace ? hit.shadingNormal : -hit.shadingNormal;
    if (glm::dot(n.shading, toViewer) <= 0.0f) n.shading = n.geometric;  // interpolation overshot
    n.lit = (n.frontFace || twoSided) ? n.shading : -n.shading;
    return n;
}

// A direction towards a spherical light seen from `distance` away under the cone cosMax
// (`frame` around the axis to its centre), uniform over that cone (pbrt's sphere sampling by
// solid angle), and the distance along it to the sphere's near side.
struct LightSample {
    Vec3 direction;
    float distance;
};

LightSample SampleSphereLight(const Frame& frame, float cosMax, float distance, float radius,
                              Vec2 u) {
    const float cosTheta = 1.0f - u.x * (1.0f - cosMax);
    const float sinTheta = std::sqrt(std::max(0.0f, 1.0f - cosTheta * cosTheta));
    const float phi = kTwoPi * u.y;
    LightSample sample;
    sample.direction = glm::normalize(
        frame.ToWorld(Vec3(sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta)));
    const float along = distance * cosTheta;
    const float offAxis2 = distance * distance * sinTheta * sinTheta;
    sample.distance = along - std::sqrt(std::max(0.0f, radius * radius - offAxis2));
    return sample;
}

}  // namespace

// Long on purpose: the per-light loop of the hot path, whose shadow hint and sums the trace
// observer's block mirrors term for term beside them (kObserved; compiled out of renders).
template <typename Observer>
void IntegratorOf<Observer>::GatherLight(uint32_t li, const SurfaceHit& hit, const Vec3& lit,
                                         const Vec3& toViewer, const MaterialData& m, int depth,
                                         uint64_t path, const StratifiedSampler& sampler,
                                         RayCounts& rays, Color& diffuse, Color& specular) const {
    const LightData& light = world_.lights[li];
    const Vec3& p = hit.position;
    const Vec3 toCenter = light.center - p;
    const float distance = glm::length(toCenter);
    if (!(distance > 0.0f)) return;
    const Vec3 axis = toCenter / distance;
    // An exact point light (or a point inside the light's sphere): one direction.
    const bool point = light.radius <= 0.0f || distance <= light.radius;
    const int count = point ? 1 : std::max(1, settings_.lightSamples);
    const float cosMax = point ? 1.0f
                               : std::sqrt(std::max(0.0f, 1.0f - (light.radius * light.radius) /
                                                                     (distance * distance)));
    const Frame frame = Frame::FromAxis(axis);
    // The shadow cache pays where neighbouring samples' shadow rays meet the same
    // blocker: towards one point. Towards points spread over a sphere they seldom do, and a
    // failed hint costs more than a hit saves (scenes/trade/soft_shadows.sdl: 5% slower
    // with it), so a spherical light's samples share a hint at this point only.
    uint32_t noHint = Geometry::kNoOccluder;
    uint32_t& occluder = point ? occluders_[size_t(depth) * world_.lights.size() + li] : noHint;
    const bool hasSpecular = MaxComponent(m.ks) > 0.0f;
    Color lightDiffuse(0.0f), lightSpecular(0.0f);
    for (int k = 0; k < count; ++k) {
        LightSample sample{axis, distance};
        if (!point) {
            sample =
                SampleSphereLight(frame, cosMax, distance, light.radius,
                                  sampler.Get2D(DecisionId(path, Decision::kLight, li), k, count));
        }
        const Vec3& l = sample.direction;
        const float cosine = glm::dot(lit, l);
        if (cosine <= 0.0f) continue;
        const Color visible = Transmittance(OffsetRayOrigin(p, hit.geometricNormal, l), l,
                                            sample.distance, occluder, rays);
        if constexpr (kObserved) {
            // The ray's share of the sums below, as they are made: the same terms.
            const float share = 1.0f / float(count);
            Color specularTerm(0.0f);
            if (hasSpecular) {
                const float cosHalf = std::max(0.0f, glm::dot(lit, glm::normalize(l + toViewer)));
                specularTerm = visible * std::pow(cosHalf, m.phongExponent);
            }
            observer_->ShadowRay(point ? RayKind::kShadow : RayKind::kLightSample, li,
                                 OffsetRayOrigin(p, hit.geometricNormal, l), l, sample.distance,
                                 visible, light.intensity * (visible * cosine) * share,
                                 light.intensity * specularTerm * share);
        }
        if (MaxComponent(visible) <= 0.0f) continue;
        // A point light's hint is what blocked the last shadow ray towards it at this
        // depth. Once a ray gets through, the next is most likely lit too, and testing
        // the old blocker first would only cost it time: forget it (SPD teapot -7%).
        if (point) occluder = Geometry::kNoOccluder;
        lightDiffuse += visible * cosine;
        if (hasSpecular) {
            const float cosHalf = std::max(0.0f, glm::dot(lit, glm::normalize(l + toViewer)));
            lightSpecular += visible * std::pow(cosHalf, m.phongExponent);
        }
    }
    const float share = 1.0f / float(count);
    diffuse += light.intensity * lightDiffuse * share;
    specular += light.intensity * lightSpecular * share;
}

// One function on purpose: the reflected and the transmitted ray are decided together (total
// internal reflection moves one's share to the other) and traced as a pair when both go on.
template <typename Observer>
void IntegratorOf<Observer>::AddReflectionAndRefraction(const Ray& ray, const SurfaceHit& hit,
                                                        const MaterialData& m, bool frontFace,
                                                        const Vec3& ngFacing, const Vec3& nsFacing,
                                                        int depth, Color weight, uint64_t path,
                                                        const StratifiedSampler& sampler,
                                                        RayCounts& rays, Color& color) const {
    const Vec3& p = hit.position;
    Color kr = m.reflectivity;
    Color kt = m.transparency;
    Vec3 refracted(0.0f);
    if (m.transmits()) {
        // Snell's law across the real surface: entering when the viewer is on the front.
        const float eta = frontFace ? 1.0f / m.ior : m.ior;
        if (!Refract(ray.direction, nsFacing, eta, &refracted)) {
            kr += kt;  // total internal reflection: the transmitted share is reflected
            kt = Color(0.0f);
        }
    }
    const bool reflects =
        MaxComponent(kr) > 0.0f && MaxComponent(weight * kr) >= settings_.minContribution;
    const bool transmits =
        MaxComponent(kt) > 0.0f && MaxComponent(weight * kt) >= settings_.minContribution;
    Ray reflected, transmitted;
    if (reflects) {
        Vec3 r = Reflect(ray.direction, nsFacing);
        if (m.gloss > 0.0f) {
            r = SampleLobe(r, m.gloss, sampler.Get2D(DecisionId(path, Decision::kGloss)));
        }
        r = KeepOnSide(r, ngFacing, true);
        ++rays.reflection;
        reflected = {OffsetRayOrigin(p, hit.geometricNormal, r), r};
    }
    if (transmits) {
        Vec3 t = refracted;
        if (m.translucency > 0.0f) {
            t = SampleLobe(t, m.translucency,
                           sampler.Get2D(DecisionId(path, Decision::kTranslucency)));
        }
        t = KeepOnSide(t, ngFacing, false);
        ++rays.refraction;
        transmitted = {OffsetRayOrigin(p, hit.geometricNormal, t), t};
    }
    const uint64_t reflectedPath = ChildPath(path, Branch::kReflection);
    const uint64_t transmittedPath = ChildPath(path, Branch::kRefraction);
    if (reflects && transmits) {
        // Independent rays from one point: their nearest hits are found together (as a
        // pixel's camera rays are), then each is shaded in the usual order.
        SurfaceHit reflectedHit, transmittedHit;
        bool anyReflected, anyTransmitted;
        world_.geometry.IntersectPair(reflected, reflectedHit, anyReflected, transmitted,
                                      transmittedHit, anyTransmitted, hitUv_);
        if constexpr (kObserved) {
            ReportFoundRay(*observer_, ReflectedKind(m), depth + 1, reflected, weight * kr,
                           anyReflected, reflectedHit);
        }
        const Color reflectedLight = anyReflected ? Shade(reflected, reflectedHit, depth + 1,
                                                          weight * kr, reflectedPath, sampler, rays)
                                                  : world_.background;
        if constexpr (kObserved) observer_->CloseRay(reflectedLight);
        color += kr * reflectedLight;
        if constexpr (kObserved) {
            ReportFoundRay(*observer_, TransmittedKind(m), depth + 1, transmitted, weight * kt,
                           anyTransmitted, transmittedHit);
        }
        const Color transmittedLight = anyTransmitted
                                           ? Shade(transmitted, transmittedHit, depth + 1,
                                                   weight * kt, transmittedPath, sampler, rays)
                                           : world_.background;
        if constexpr (kObserved) observer_->CloseRay(transmittedLight);
        color += kt * transmittedLight;
    } else if (reflects) {
        if constexpr (kObserved)
            observer_->OpenRay(ReflectedKind(m), depth + 1, reflected, weight * kr);
        const Color reflectedLight =
            Trace(reflected, depth + 1, weight * kr, reflectedPath, sampler, rays);
        if constexpr (kObserved) observer_->CloseRay(reflectedLight);
        color += kr * reflectedLight;
    } else if (transmits) {
        if constexpr (kObserved) {
            observer_->OpenRay(TransmittedKind(m), depth + 1, transmitted, weight * kt);
        }
        const Color transmittedLight =
            Trace(transmitted, depth + 1, weight * kt, transmittedPath, sampler, rays);
        if constexpr (kObserved) observer_->CloseRay(transmittedLight);
        color += kt * transmittedLight;
    }
}

template <typename Observer>
Color IntegratorOf<Observer>::Shade(const Ray& ray, const SurfaceHit& hit, int depth, Color weight,
                                    uint64_t path, const StratifiedSampler& sampler,
                                    RayCounts& rays) const {
    const MaterialData& m = world_.materials[hit.material];
    const Vec3 toViewer = -ray.direction;
    const FacingNormals n = FaceViewer(hit, toViewer, m.twoSided);

    Color diffuse(0.0f), specular(0.0f);
    for (uint32_t li = 0; li < world_.lights.size(); ++li) {
        GatherLight(li, hit, n.lit, toViewer, m, depth, path, sampler, rays, diffuse, specular);
    }
    Color texel(1.0f);
    if (m.texture >= 0) {
        texel = world_.textures[size_t(m.texture)].Lookup(hit.uv * m.textureScale + m.textureOffset,
                                                          m.wrap);
    }
    Color color = texel * (m.ka * world_.ambient + m.kd * diffuse) + m.ks * specular;
    if constexpr (kObserved) observer_->Shaded(texel, m, color);

    if (depth >= maxDepth_) return color;
    AddReflectionAndRefraction(ray, hit, m, n.frontFace, n.geometric, n.shading, depth, weight,
                               path, sampler, rays, color);
    return color;
}

template class IntegratorOf<NoRayObserver>;
template class IntegratorOf<RayTree>;

}  // namespace rayfarm::render
