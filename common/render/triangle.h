#pragma once

#include <cmath>
#include <utility>

#include "common/geometry/bounds.h"
#include "common/geometry/ray.h"

namespace rayfarm::render {

// The watertight ray/triangle test of Woop, Benthin and Wald, "Watertight Ray/Triangle
// Intersection" (JCGT 2(1), 2013). The ray is turned into a shear that maps its direction to
// +z; the triangle's vertices are translated by the origin and sheared, and the 2D edge
// functions U, V, W decide coverage. A shared edge's edge function is computed from the same
// two transformed vertices by both triangles and comes out exactly negated (rounding to
// nearest is symmetric), so a ray can pass through neither of them: no cracks at edges or
// vertices. Edge functions that round to exactly zero are recomputed in double precision, as
// the paper does, so that the zero case (the ray through an edge or vertex) is exact.

// The per-ray part of the test, computed once per ray.
struct TriangleRay {
    Vec3 origin;
    int kx = 0, ky = 1, kz = 2;    // kz: the dominant axis of the direction
    float sx = 0, sy = 0, sz = 1;  // the shear

    TriangleRay() = default;
    explicit TriangleRay(const Ray& ray) : origin(ray.origin) {
        const Vec3 d = ray.direction;
        const Vec3 a = glm::abs(d);
        kz = a.x > a.y ? (a.x > a.z ? 0 : 2) : (a.y > a.z ? 1 : 2);
        kx = kz == 2 ? 0 : kz + 1;
        ky = kx == 2 ? 0 : kx + 1;
        // Keep the winding of the sheared triangle, so that U, V, W keep their meaning.
        if (d[kz] < 0.0f) std::swap(kx, ky);
        sx = d[kx] / d[kz];
        sy = d[ky] / d[kz];
        sz = 1.0f / d[kz];
    }
};

// Barycentric coordinates (b0 of p0, b1 of p1, b2 of p2; they sum to 1) and t of a hit.
struct TriangleHit {
    float t = kInfinity;
    float b0 = 0, b1 = 0, b2 = 0;
};

inline Bounds3 TriangleBounds(const Vec3& p0, const Vec3& p1, const Vec3& p2) {
    Bounds3 b;
    b.Extend(p0);
    b.Extend(p1);
    b.Extend(p2);
    return b;
}

// A hit with t in (0, tMax); false otherwise. Both sides are hit. A degenerate (zero-area, as
// seen along the ray) triangle has determinant 0 and is never hit; no division by it happens.
[[gnu::always_inline]] inline bool IntersectTriangle(const TriangleRay& ray, const Vec3& p0,
                                                     const Vec3& p1, const Vec3& p2, float tMax,
                                                     TriangleHit& hit) {
    // Plain arrays: indexing a glm vector by a variable goes through a switch.
    const float a[3] = {p0.x - ray.origin.x, p0.y - ray.origin.y, p0.z - ray.origin.z};
    const float b[3] = {p1.x - ray.origin.x, p1.y - ray.origin.y, p1.z - ray.origin.z};
    const float c[3] = {p2.x - ray.origin.x, p2.y - ray.origin.y, p2.z - ray.origin.z};
    const int kx = ray.kx, ky = ray.ky, kz = ray.kz;
    const float ax = a[kx] - ray.sx * a[kz];
    const float ay = a[ky] - ray.sy * a[kz];
    const float bx = b[kx] - ray.sx * b[kz];
    const float by = b[ky] - ray.sy * b[kz];
    const float cx = c[kx] - ray.sx * c[kz];
    const float cy = c[ky] - ray.sy * c[kz];

    float u = cx * by - cy * bx;
    float v = ax * cy - ay * cx;
    float w = bx * ay - by * ax;
    if (u == 0.0f || v == 0.0f || w == 0.0f) {
        // The products of floats are exact in double, so these signs are exact.
        u = float(double(cx) * double(by) - double(cy) * double(bx));
        v = float(double(ax) * double(cy) - double(ay) * double(cx));
        w = float(double(bx) * double(ay) - double(by) * double(ax));
    }
    if ((u < 0.0f || v < 0.0f || w < 0.0f) && (u > 0.0f || v > 0.0f || w > 0.0f)) return false;
    const float det = u + v + w;
    if (det == 0.0f) return false;

    const float az = ray.sz * a[kz];
    const float bz = ray.sz * b[kz];
    const float cz = ray.sz * c[kz];
    const float tScaled = u * az + v * bz + w * cz;
    // t = tScaled / det must lie in (0, tMax); compare before dividing, by det's sign.
    if (det < 0.0f ? (tScaled >= 0.0f || tScaled <= tMax * det)
                   : (tScaled <= 0.0f || tScaled >= tMax * det)) {
        return false;
    }
    const float invDet = 1.0f / det;
    const float t = tScaled * invDet;
    if (!(t > 0.0f && t < tMax)) return false;  // the division can round onto a bound
    hit.t = t;
    hit.b0 = u * invDet;
    hit.b1 = v * invDet;
    hit.b2 = w * invDet;
    return true;
}

}  // namespace rayfarm::render
