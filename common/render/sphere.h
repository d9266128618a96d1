#pragma once

#include <algorithm>
#include <cmath>
#include <utility>

#include "common/geometry/bounds.h"
#include "common/geometry/ray.h"

namespace rayfarm::render {

// A sphere in render space. The intersector is shared by the BVH and by tests, which compare
// against it directly, so it takes plain values and returns only t.
struct SphereShape {
    Vec3 center;
    float radius = 0;
};

inline Bounds3 SphereBounds(const SphereShape& s) {
    return {s.center - Vec3(s.radius), s.center + Vec3(s.radius)};
}

// The roots t of |o + t d - c| = r with t in (0, tMax), nearest first, in `t`; returns how
// many (0, 1 or 2). Follows Haines et al., "Precision Improvements for Ray/Sphere
// Intersection" (Ray Tracing Gems, ch. 7): everything is relative to the centre; the
// discriminant is computed as a (r^2 - |f - (b/a) d|^2), whose squared length is of the ray's
// distance from the centre rather than the difference of two large squares; and the two roots
// come from the cancellation-free pair q / a and c / q. A ray starting inside has one root,
// the far side.
inline int SphereRoots(const SphereShape& s, const Vec3& origin, const Vec3& direction, float tMax,
                       float (&t)[2]) {
    const Vec3 f = origin - s.center;
    const float a = glm::dot(direction, direction);
    const float b = glm::dot(f, direction);  // half the usual b
    const float c = glm::dot(f, f) - s.radius * s.radius;
    const Vec3 l = f - (b / a) * direction;  // from the centre to the ray's closest point
    const float discriminant = a * (s.radius * s.radius - glm::dot(l, l));
    if (!(discriminant >= 0.0f)) return 0;  // also rejects NaN from a zero direction
    const float q = -b - std::copysign(std::sqrt(discriminant), b);
    if (q == 0.0f) return 0;  // tangent exactly at the origin: no root in (0, tMax)
    float t0 = c / q;
    float t1 = q / a;
    if (t0 > t1) std::swap(t0, t1);
    int count = 0;
    if (t0 > 0.0f && t0 < tMax) t[count++] = t0;
    if (t1 > 0.0f && t1 < tMax) t[count++] = t1;
    return count;
}

// The smallest root with t in (0, tMax); false if there is none.
inline bool IntersectSphere(const SphereShape& s, const Vec3& origin, const Vec3& direction,
                            float tMax, float& tHit) {
    float t[2];
    if (SphereRoots(s, origin, direction, tMax, t) == 0) return false;
    tHit = t[0];
    return true;
}

struct SphereSurface {
    Vec3 position;
    Vec3 normal;  // outward, unit
    Vec2 uv;
};

// The surface at a computed hit point, re-projected onto the sphere (c + r * normalize(p - c)),
// which removes most of the error o + t d accumulated along the ray. uv: u is the longitude
// atan2(z, x) / 2pi in [0, 1), v the polar angle from +y over pi in [0, 1] (0 at the top);
// without `withUv` it is left 0, which saves an atan2 and an acos where no texture reads it.
inline SphereSurface SphereSurfaceAt(const SphereShape& s, const Vec3& pHit, bool withUv = true) {
    constexpr float kInvPi = 0.318309886183790671538f;
    constexpr float kInv2Pi = 0.159154943091895335769f;
    Vec3 n = pHit - s.center;
    const float length = glm::length(n);
    n = length > 0.0f ? n / length : Vec3(0, 1, 0);
    if (!withUv) return {s.center + s.radius * n, n, Vec2(0.0f)};
    float u = std::atan2(n.z, n.x) * kInv2Pi;
    if (u < 0.0f) u += 1.0f;
    if (u >= 1.0f) u = 0.0f;  // -tiny + 1 rounds up to 1
    const float v = std::acos(std::clamp(n.y, -1.0f, 1.0f)) * kInvPi;
    return {s.center + s.radius * n, n, Vec2(u, v)};
}

}  // namespace rayfarm::render
