#pragma once

// Four triangles of a BVH leaf stored side by side (structure of arrays, as Embree's
// Triangle4; a leaf of up to eight triangles has one or two blocks), tested four at a time
// with the watertight test of triangle.h.
//
// Exactness: the 4-wide code computes, lane by lane, the same IEEE operations in the same order
// as IntersectTriangle (sub, mul, add and div are correctly rounded in SSE as in scalar code;
// -ffp-contract=off keeps FMA out), so every U, V, W, det and t-scaled value is the scalar one.
// The tests that do not depend on tMax (edge signs, det = 0) are final; the tMax-dependent ones
// are finished per lane in lane order against the tMax lowered so far, from the stored lane
// values, which is exactly what the plain scalar loop over the four triangles computes. Lanes
// with an edge function exactly zero get the whole scalar test, since it recomputes them in
// double.

#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "common/render/triangle.h"

namespace rayfarm::render {

struct alignas(16) TriangleBlock {
    float p[3][3][4];      // [vertex][axis][lane]
    uint32_t triangle[4];  // index among all triangles; unused lanes are never reported

    Vec3 Vertex(int vertex, int lane) const {
        return Vec3(p[vertex][0][lane], p[vertex][1][lane], p[vertex][2][lane]);
    }
};
static_assert(sizeof(TriangleBlock) == 160);

// A ray's part of the test, made once per ray: TriangleRay and its values in four lanes.
struct TriangleRay4 {
    TriangleRay ray;
#if defined(__SSE2__)
    __m128 ox, oy, oz;  // origin[kx], origin[ky], origin[kz]
    __m128 sx, sy, sz;
#endif

    TriangleRay4() = default;  // for a query that meets no triangle
    explicit TriangleRay4(const Ray& r) : ray(r) {
#if defined(__SSE2__)
        const float origin[3] = {ray.origin.x, ray.origin.y, ray.origin.z};
        ox = _mm_set1_ps(origin[ray.kx]);
        oy = _mm_set1_ps(origin[ray.ky]);
        oz = _mm_set1_ps(origin[ray.kz]);
        sx = _mm_set1_ps(ray.sx);
        sy = _mm_set1_ps(ray.sy);
        sz = _mm_set1_ps(ray.sz);
#endif
    }
};

// The intermediate values of the scalar test for the four lanes of a block.
struct alignas(16) TriangleLanes {
    float u[4], v[4], w[4], det[4], tScaled[4];
    uint32_t candidates = 0;  // lanes that may hit with t in (0, tMax) for the tMax given
    uint32_t zeroEdges = 0;   // candidates with an edge function exactly zero
};

// Fills `out` for the first `lanes` lanes of `block`; returns out.candidates. A lane left out
// is one the scalar test rejects for this tMax (and so for any smaller one).
// Long on purpose: one straight run of vector steps that mirrors the scalar test line for line
// (the order of operations is what keeps the two bit-identical), with its scalar fallback.
[[gnu::always_inline]] inline uint32_t EvaluateTriangleBlock(const TriangleRay4& r,
                                                             const TriangleBlock& block, int lanes,
                                                             float tMax, TriangleLanes& out) {
    const uint32_t laneMask = (1u << lanes) - 1u;
#if defined(__SSE2__)
    const int kx = r.ray.kx, ky = r.ray.ky, kz = r.ray.kz;
    // a[k] = p0[k] - origin[k], then the shear, exactly as in IntersectTriangle.
    const __m128 aZ = _mm_sub_ps(_mm_load_ps(block.p[0][kz]), r.oz);
    const __m128 bZ = _mm_sub_ps(_mm_load_ps(block.p[1][kz]), r.oz);
    const __m128 cZ = _mm_sub_ps(_mm_load_ps(block.p[2][kz]), r.oz);
    const auto sheared = [](const float* p, __m128 o, __m128 shear, __m128 z) {
        return _mm_sub_ps(_mm_sub_ps(_mm_load_ps(p), o), _mm_mul_ps(shear, z));
    };
    const __m128 ax = sheared(block.p[0][kx], r.ox, r.sx, aZ);
    const __m128 ay = sheared(block.p[0][ky], r.oy, r.sy, aZ);
    const __m128 bx = sheared(block.p[1][kx], r.ox, r.sx, bZ);
    const __m128 by = sheared(block.p[1][ky], r.oy, r.sy, bZ);
    const __m128 cx = sheared(block.p[2][kx], r.ox, r.sx, cZ);
    const __m128 cy = sheared(block.p[2][ky], r.oy, r.sy, cZ);
    const __m128 u = _mm_sub_ps(_mm_mul_ps(cx, by), _mm_mul_ps(cy, bx));
    const __m128 v = _mm_sub_ps(_mm_mul_ps(ax, cy), _mm_mul_ps(ay, cx));
    const __m128 w = _mm_sub_ps(_mm_mul_ps(bx, ay), _mm_mul_ps(by, ax));

    const __m128 zero = _mm_setzero_ps();
    const __m128 anyZero =
        _mm_or_ps(_mm_cmpeq_ps(u, zero), _mm_or_ps(_mm_cmpeq_ps(v, zero), _mm_cmpeq_ps(w, zero)));
    const __m128 anyNegative =
        _mm_or_ps(_mm_cmplt_ps(u, zero), _mm_or_ps(_mm_cmplt_ps(v, zero), _mm_cmplt_ps(w, zero)));
    const __m128 anyPositive =
        _mm_or_ps(_mm_cmpgt_ps(u, zero), _mm_or_ps(_mm_cmpgt_ps(v, zero), _mm_cmpgt_ps(w, zero)));
    const __m128 det = _mm_add_ps(_mm_add_ps(u, v), w);
    const __m128 tScaled = _mm_add_ps(
        _mm_add_ps(_mm_mul_ps(u, _mm_mul_ps(r.sz, aZ)), _mm_mul_ps(v, _mm_mul_ps(r.sz, bZ))),
        _mm_mul_ps(w, _mm_mul_ps(r.sz, cZ)));
    const __m128 tMaxDet = _mm_mul_ps(_mm_set1_ps(tMax), det);
    const __m128 negativeDet = _mm_cmplt_ps(det, zero);
    const __m128 rejectNegative =
        _mm_or_ps(_mm_cmpge_ps(tScaled, zero), _mm_cmple_ps(tScaled, tMaxDet));
    const __m128 rejectPositive =
        _mm_or_ps(_mm_cmple_ps(tScaled, zero), _mm_cmpge_ps(tScaled, tMaxDet));
    const __m128 reject =
        _mm_or_ps(_mm_or_ps(_mm_and_ps(anyNegative, anyPositive), _mm_cmpeq_ps(det, zero)),
                  _mm_or_ps(_mm_and_ps(negativeDet, rejectNegative),
                            _mm_andnot_ps(negativeDet, rejectPositive)));
    const uint32_t zeroLanes = uint32_t(_mm_movemask_ps(anyZero)) & laneMask;
    const uint32_t kept = ~uint32_t(_mm_movemask_ps(reject)) & laneMask;
    out.candidates = zeroLanes | kept;
    out.zeroEdges = zeroLanes;
    if (out.candidates != 0) {
        _mm_store_ps(out.u, u);
        _mm_store_ps(out.v, v);
        _mm_store_ps(out.w, w);
        _mm_store_ps(out.det, det);
        _mm_store_ps(out.tScaled, tScaled);
    }
#else
    // Without SSE every lane goes to the whole scalar test, which is exact by definition.
    (void)r;
    (void)block;
    (void)tMax;
    out.candidates = laneMask;
    out.zeroEdges = laneMask;
#endif
    return out.candidates;
}

// The rest of IntersectTriangle for a candidate lane without a zero edge function: the range
// tests against the current tMax and the division, from the lane's stored values.
[[gnu::always_inline]] inline bool FinishTriangleLane(const TriangleLanes& lanes, int lane,
                                                      float tMax, TriangleHit& hit) {
    const float det = lanes.det[lane];
    const float tScaled = lanes.tScaled[lane];
    if (det < 0.0f ? (tScaled >= 0.0f || tScaled <= tMax * det)
                   : (tScaled <= 0.0f || tScaled >= tMax * det)) {
        return false;
    }
    const float invDet = 1.0f / det;
    const float t = tScaled * invDet;
    if (!(t > 0.0f && t < tMax)) return false;
    hit.t = t;
    hit.b0 = lanes.u[lane] * invDet;
    hit.b1 = lanes.v[lane] * invDet;
    hit.b2 = lanes.w[lane] * invDet;
    return true;
}

// The nearest hit with t in (0, tMax) among the first `lanes` lanes, found as the scalar loop
// over them in lane order finds it: each hit lowers tMax and overwrites `hit`. Returns the
// lane hit last, or -1.
[[gnu::always_inline]] inline int IntersectTriangleBlock(const TriangleRay4& r,
                                                         const TriangleBlock& block, int lanes,
                                                         float& tMax, TriangleHit& hit) {
    TriangleLanes values;
    uint32_t mask = EvaluateTriangleBlock(r, block, lanes, tMax, values);
    int found = -1;
    while (mask != 0) {
        const int lane = __builtin_ctz(mask);
        mask &= mask - 1;
        const bool hitLane =
            (values.zeroEdges >> lane) & 1u
                ? IntersectTriangle(r.ray, block.Vertex(0, lane), block.Vertex(1, lane),
                                    block.Vertex(2, lane), tMax, hit)
                : FinishTriangleLane(values, lane, tMax, hit);
        if (hitLane) {
            tMax = hit.t;
            found = lane;
        }
    }
    return found;
}

// The first of the first `lanes` lanes hit with t in (0, tMax), or -1: for any-hit queries.
// Only the lanes set in `candidates` count (bit i for lane i); `others` gets the lanes outside
// them that the 4-wide filter could not rule out (a superset of those hit).
[[gnu::always_inline]] inline int OccludingTriangleLane(const TriangleRay4& r,
                                                        const TriangleBlock& block, int lanes,
                                                        float tMax, uint32_t candidates,
                                                        uint32_t& others) {
    TriangleLanes values;
    uint32_t mask = EvaluateTriangleBlock(r, block, lanes, tMax, values);
    others = mask & ~candidates;
    mask &= candidates;
    while (mask != 0) {
        const int lane = __builtin_ctz(mask);
        mask &= mask - 1;
        TriangleHit hit;
        const bool hitLane =
            (values.zeroEdges >> lane) & 1u
                ? IntersectTriangle(r.ray, block.Vertex(0, lane), block.Vertex(1, lane),
                                    block.Vertex(2, lane), tMax, hit)
                : FinishTriangleLane(values, lane, tMax, hit);
        if (hitLane) return lane;
    }
    return -1;
}

[[gnu::always_inline]] inline int OccludingTriangleLane(const TriangleRay4& r,
                                                        const TriangleBlock& block, int lanes,
                                                        float tMax) {
    uint32_t others;
    return OccludingTriangleLane(r, block, lanes, tMax, 0xfu, others);
}

}  // namespace rayfarm::render
