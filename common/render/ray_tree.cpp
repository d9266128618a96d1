#include "common/render/ray_tree.h"

#include <cmath>

#include "common/util/check.h"

namespace rayfarm::render {
namespace {

bool Finite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

const char* RayKindName(RayKind kind) {
    switch (kind) {
        case RayKind::kCamera:
            return "camera";
        case RayKind::kReflection:
            return "reflection";
        case RayKind::kGloss:
            return "gloss";
        case RayKind::kRefraction:
            return "refraction";
        case RayKind::kTranslucency:
            return "translucency";
        case RayKind::kShadow:
            return "shadow";
        case RayKind::kLightSample:
            return "light sample";
    }
    return "?";
}

bool TracedRay::NonFinite() const {
    const bool surfaceFinite = !hit || (std::isfinite(surface.t) && Finite(surface.position) &&
                                        Finite(surface.shadingNormal));
    return !(Finite(origin) && Finite(direction) && Finite(weight) && surfaceFinite &&
             Finite(local) && Finite(radiance) && std::isfinite(distance) &&
             Finite(transmittance) && Finite(contribution));
}

void RayTree::OpenRay(RayKind kind, int depth, const Ray& ray, const Color& weight) {
    if (!active_) return;
    TracedRay traced;
    traced.kind = kind;
    traced.depth = depth;
    traced.parent = open_.empty() ? -1 : open_.back();
    traced.origin = ray.origin;
    traced.direction = ray.direction;
    traced.weight = weight;
    open_.push_back(int(rays_.size()));
    rays_.push_back(traced);
}

void RayTree::RayHit(const SurfaceHit& hit) {
    if (!active_) return;
    RAYFARM_CHECK(!open_.empty());
    TracedRay& ray = rays_[size_t(open_.back())];
    ray.hit = true;
    ray.surface = hit;
}

void RayTree::RayMissed() {
    if (!active_) return;
    RAYFARM_CHECK(!open_.empty());
    rays_[size_t(open_.back())].hit = false;
}

void RayTree::ShadowRay(RayKind kind, uint32_t light, const Vec3& origin, const Vec3& direction,
                        float distance, const Color& transmittance, const Color& diffuse,
                        const Color& specular) {
    if (!active_) return;
    RAYFARM_CHECK(!open_.empty());
    const TracedRay& surface = rays_[size_t(open_.back())];
    TracedRay shadow;
    shadow.kind = kind;
    shadow.depth = surface.depth;
    shadow.parent = open_.back();
    shadow.origin = origin;
    shadow.direction = direction;
    shadow.weight = surface.weight;
    shadow.light = light;
    shadow.distance = distance;
    shadow.transmittance = transmittance;
    shadows_.push_back({rays_.size(), diffuse, specular});
    rays_.push_back(shadow);
}

void RayTree::Shaded(const Color& texel, const MaterialData& material, const Color& local) {
    if (!active_) return;
    RAYFARM_CHECK(!open_.empty());
    TracedRay& surface = rays_[size_t(open_.back())];
    surface.local = local;
    // A shadow ray's light enters the colour as the Phong model weighs it; summed over the
    // surface's shadow rays these are its diffuse and specular terms.
    for (const PendingShadow& pending : shadows_) {
        TracedRay& shadow = rays_[pending.ray];
        shadow.contribution = shadow.weight * (texel * material.kd * pending.diffuse +
                                               material.ks * pending.specular);
    }
    shadows_.clear();
}

void RayTree::CloseRay(const Color& radiance) {
    if (!active_) return;
    RAYFARM_CHECK(!open_.empty());
    TracedRay& ray = rays_[size_t(open_.back())];
    ray.radiance = radiance;
    ray.contribution = ray.weight * radiance;
    open_.pop_back();
}

void RayTree::EndSample(const Color& traced, const Color& stored) {
    if (!active_) return;
    traced_ = traced;
    stored_ = stored;
    active_ = false;
}

}  // namespace rayfarm::render
