#pragma once

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <utility>

#include "common/geometry/bounds.h"
#include "common/geometry/frame.h"
#include "common/geometry/ray.h"

namespace rayfarm::render {

// The lateral surface of a truncated cone (no caps) between a circle of baseRadius around
// `base` and one of apexRadius around base + length * axis; a cylinder when the radii are
// equal, a true cone when one of them is 0. Nine floats, so that it packs like a triangle.
struct ConeShape {
    Vec3 base;
    float length = 0;  // 0 marks a degenerate cone that is never hit
    Vec3 axis;         // unit, from base to apex
    float baseRadius = 0;
    float apexRadius = 0;

    // Radius change per unit of height: the slope of the side.
    float Slope() const { return (apexRadius - baseRadius) / length; }
};

inline ConeShape MakeCone(const Vec3& base, float baseRadius, const Vec3& apex, float apexRadius) {
    ConeShape s;
    s.base = base;
    const Vec3 h = apex - base;
    const float length = glm::length(h);
    const bool valid = length > 0.0f && std::isfinite(length) && baseRadius >= 0.0f &&
                       apexRadius >= 0.0f && (baseRadius > 0.0f || apexRadius > 0.0f);
    s.length = valid ? length : 0.0f;
    s.axis = valid ? h / length : Vec3(0, 0, 1);
    s.baseRadius = baseRadius;
    s.apexRadius = apexRadius;
    return s;
}

// The box of the two end circles: the side is their convex hull, and a box of a convex hull
// is the union of the boxes of what it is the hull of. A circle of radius r with unit normal
// w reaches r * sqrt(1 - w_i^2) from its centre along axis i.
inline Bounds3 ConeBounds(const ConeShape& s) {
    const Vec3 reach = glm::sqrt(glm::max(Vec3(0.0f), Vec3(1.0f) - s.axis * s.axis));
    const Vec3 apex = s.base + s.length * s.axis;
    Bounds3 b;
    b.Extend(s.base - s.baseRadius * reach);
    b.Extend(s.base + s.baseRadius * reach);
    b.Extend(apex - s.apexRadius * reach);
    b.Extend(apex + s.apexRadius * reach);
    return b;
}

// The smallest t in (0, tMax) where the ray meets the side between the two circles.
// In the cone's frame a point is (height z along the axis, radial vector q); the side is
// |q| = r0 + k z for z in [0, length]. With the ray's q(t) = qo + t qd and z(t) = zo + t zd this
// is a t^2 + 2 b t + c = 0 with
//   a = |qd|^2 - (k zd)^2,   b = qo.qd - (k zd) ro,   c = |qo|^2 - ro^2,   ro = r0 + k zo.
// Its discriminant b^2 - a c equals |ro qd - k zd qo|^2 - |qo x qd|^2 exactly (Lagrange's
// identity), which we use instead: like the sphere form of Haines et al. it avoids subtracting
// the large b^2 and a c of a ray far from the cone. Roots come from q / a and c / q.
inline bool IntersectCone(const ConeShape& s, const Vec3& origin, const Vec3& direction, float tMax,
                          float& tHit) {
    if (!(s.length > 0.0f)) return false;
    const float k = s.Slope();
    const Vec3 f = origin - s.base;
    const float zo = glm::dot(f, s.axis);
    const float zd = glm::dot(direction, s.axis);
    const Vec3 qo = f - zo * s.axis;
    const Vec3 qd = direction - zd * s.axis;
    const float ro = s.baseRadius + k * zo;
    const float kzd = k * zd;
    const float a = glm::dot(qd, qd) - kzd * kzd;
    const float b = glm::dot(qo, qd) - kzd * ro;
    const float c = glm::dot(qo, qo) - ro * ro;
    const Vec3 spread = ro * qd - kzd * qo;
    const Vec3 crossed = glm::cross(qo, qd);
    const float discriminant = glm::dot(spread, spread) - glm::dot(crossed, crossed);
    if (!(discriminant >= 0.0f)) return false;
    const float q = -(b + std::copysign(std::sqrt(discriminant), b));
    if (q == 0.0f) return false;  // a double root at t = 0, or nothing
    // a == 0 (the ray parallel to a line of the side) leaves one finite root, c / q; q / a is
    // then an infinity that the range test rejects.
    float t0 = q / a;
    float t1 = c / q;
    if (t0 > t1) std::swap(t0, t1);
    for (const float t : {t0, t1}) {
        if (!(t > 0.0f && t < tMax)) continue;
        const float z = zo + t * zd;
        if (z >= 0.0f && z <= s.length) {
            tHit = t;
            return true;
        }
    }
    return false;
}

struct ConeSurface {
    Vec3 position;
    Vec3 normal;  // outward, unit
    Vec2 uv;      // u: angle around the axis / 2pi in [0, 1); v: height / length in [0, 1]
};

// The surface at a computed hit point, re-projected onto the side at the same height and
// angle. The outward normal is the gradient of |q| - (r0 + k z): q/|q| - k axis. Without
// `withUv` the uv is left 0 (no atan2).
inline ConeSurface ConeSurfaceAt(const ConeShape& s, const Vec3& pHit, bool withUv = true) {
    constexpr float kInv2Pi = 0.159154943091895335769f;
    const Frame frame = Frame::FromAxis(s.axis);
    const Vec3 f = pHit - s.base;
    const float height = glm::dot(f, s.axis);
    const Vec3 q = f - height * s.axis;
    const float qLength = glm::length(q);
    // At the tip of a true cone the direction around the axis is undefined; pick one.
    const Vec3 radial = qLength > 0.0f ? q / qLength : frame.u;
    const float z = std::clamp(height, 0.0f, s.length);
    const float fraction = z / s.length;
    const float radius = s.baseRadius + (s.apexRadius - s.baseRadius) * fraction;
    float u = 0.0f;
    if (withUv) {
        u = std::atan2(glm::dot(radial, frame.v), glm::dot(radial, frame.u)) * kInv2Pi;
        if (u < 0.0f) u += 1.0f;
        if (u >= 1.0f) u = 0.0f;
    }
    return {s.base + z * s.axis + radius * radial, glm::normalize(radial - s.Slope() * s.axis),
            withUv ? Vec2(u, fraction) : Vec2(0.0f)};
}

}  // namespace rayfarm::render
