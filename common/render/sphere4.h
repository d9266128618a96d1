#pragma once

// Four spheres of a BVH leaf side by side (a leaf of up to eight has one or two blocks),
// intersected four at a time with the very arithmetic of IntersectSphere (sphere.h).
//
// Exactness: every lane computes the scalar test's IEEE operations in its order (sub, mul, add,
// div and sqrt are correctly rounded in SSE as in scalar code; copysign and negation are sign
// bit operations; -ffp-contract=off keeps FMA out), so each lane's roots are the scalar ones.
// A lane's hit against the leaf's entry tMax is its nearer root in (0, tMax), else the farther;
// against a smaller tMax the scalar test gives that same root if it is below the smaller tMax
// and no root otherwise (the farther root is never below the nearer), so finishing the lanes
// in lane order against the tMax lowered so far finds exactly the scalar loop's hits.

#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "common/render/sphere.h"

namespace rayfarm::render {

struct alignas(16) SphereBlock {
    float center[3][4];  // [axis][lane]
    float radius[4];
    uint32_t sphere[4];  // index among all spheres; unused lanes have radius 0 and never hit

    SphereShape Shape(int lane) const {
        return {Vec3(center[0][lane], center[1][lane], center[2][lane]), radius[lane]};
    }
};
static_assert(sizeof(SphereBlock) == 80);

// A ray's part of the test, made once per ray.
struct SphereRay4 {
    Vec3 origin, direction;
#if defined(__SSE2__)
    __m128 ox, oy, oz, dx, dy, dz;
    __m128 a;  // dot(d, d), as IntersectSphere computes it
#endif

    SphereRay4() = default;  // for a query that meets no sphere
    explicit SphereRay4(const Ray& r) : origin(r.origin), direction(r.direction) {
#if defined(__SSE2__)
        ox = _mm_set1_ps(origin.x);
        oy = _mm_set1_ps(origin.y);
        oz = _mm_set1_ps(origin.z);
        dx = _mm_set1_ps(direction.x);
        dy = _mm_set1_ps(direction.y);
        dz = _mm_set1_ps(direction.z);
        a = _mm_set1_ps(glm::dot(direction, direction));
#endif
    }
};

// Each lane's root with t in (0, tMax), as IntersectSphere would return it; the result has
// bit i set when lane i (< lanes) has one.
[[gnu::always_inline]] inline uint32_t SphereBlockRoots(const SphereRay4& r,
                                                        const SphereBlock& block, int lanes,
                                                        float tMax, float (&tHit)[4]) {
    const uint32_t laneMask = (1u << lanes) - 1u;
#if defined(__SSE2__)
    // glm::dot(p, q) is (p.x q.x + p.y q.y) + p.z q.z.
    const auto dot = [](__m128 px, __m128 py, __m128 pz, __m128 qx, __m128 qy, __m128 qz) {
        return _mm_add_ps(_mm_add_ps(_mm_mul_ps(px, qx), _mm_mul_ps(py, qy)), _mm_mul_ps(pz, qz));
    };
    const __m128 fx = _mm_sub_ps(r.ox, _mm_load_ps(block.center[0]));
    const __m128 fy = _mm_sub_ps(r.oy, _mm_load_ps(block.center[1]));
    const __m128 fz = _mm_sub_ps(r.oz, _mm_load_ps(block.center[2]));
    const __m128 radius = _mm_load_ps(block.radius);
    const __m128 r2 = _mm_mul_ps(radius, radius);
    const __m128 b = dot(fx, fy, fz, r.dx, r.dy, r.dz);
    const __m128 c = _mm_sub_ps(dot(fx, fy, fz, fx, fy, fz), r2);
    const __m128 ba = _mm_div_ps(b, r.a);
    const __m128 lx = _mm_sub_ps(fx, _mm_mul_ps(ba, r.dx));
    const __m128 ly = _mm_sub_ps(fy, _mm_mul_ps(ba, r.dy));
    const __m128 lz = _mm_sub_ps(fz, _mm_mul_ps(ba, r.dz));
    const __m128 discriminant = _mm_mul_ps(r.a, _mm_sub_ps(r2, dot(lx, ly, lz, lx, ly, lz)));
    const __m128 zero = _mm_setzero_ps();
    const uint32_t real = uint32_t(_mm_movemask_ps(_mm_cmpge_ps(discriminant, zero))) & laneMask;
    if (real == 0) return 0;  // the common case: the ray misses all four
    const __m128 sign = _mm_set1_ps(-0.0f);
    // copysign(sqrt, b): the root is >= 0 (or NaN, in a lane already dropped), so its sign
    // bit is clear and b's is or-ed in.
    const __m128 root = _mm_or_ps(_mm_sqrt_ps(discriminant), _mm_and_ps(b, sign));
    const __m128 q = _mm_sub_ps(_mm_xor_ps(b, sign), root);
    __m128 t0 = _mm_div_ps(c, q);
    __m128 t1 = _mm_div_ps(q, r.a);
    const __m128 swap = _mm_cmpgt_ps(t0, t1);
    const __m128 lower = _mm_or_ps(_mm_and_ps(swap, t1), _mm_andnot_ps(swap, t0));
    t1 = _mm_or_ps(_mm_and_ps(swap, t0), _mm_andnot_ps(swap, t1));
    t0 = lower;
    const __m128 tMax4 = _mm_set1_ps(tMax);
    const __m128 nearIn = _mm_and_ps(_mm_cmpgt_ps(t0, zero), _mm_cmplt_ps(t0, tMax4));
    const __m128 farIn = _mm_and_ps(_mm_cmpgt_ps(t1, zero), _mm_cmplt_ps(t1, tMax4));
    _mm_store_ps(tHit, _mm_or_ps(_mm_and_ps(nearIn, t0), _mm_andnot_ps(nearIn, t1)));
    const uint32_t tangent = uint32_t(_mm_movemask_ps(_mm_cmpeq_ps(q, zero)));
    return real & ~tangent & uint32_t(_mm_movemask_ps(_mm_or_ps(nearIn, farIn)));
#else
    uint32_t found = 0;
    for (int lane = 0; lane < lanes; ++lane) {
        if (IntersectSphere(block.Shape(lane), r.origin, r.direction, tMax, tHit[lane])) {
            found |= 1u << lane;
        }
    }
    return found;
#endif
}

// The nearest hit with t in (0, tMax) among the first `lanes` lanes, as the scalar loop over
// them in lane order finds it: lowers tMax to it and returns its lane, or -1.
[[gnu::always_inline]] inline int IntersectSphereBlock(const SphereRay4& r,
                                                       const SphereBlock& block, int lanes,
                                                       float& tMax) {
    float tHit[4];
    uint32_t mask = SphereBlockRoots(r, block, lanes, tMax, tHit);
    int found = -1;
    while (mask != 0) {
        const int lane = __builtin_ctz(mask);
        mask &= mask - 1;
        if (tHit[lane] < tMax) {
            tMax = tHit[lane];
            found = lane;
        }
    }
    return found;
}

// The first of the first `lanes` lanes hit with t in (0, tMax), or -1: for any-hit queries.
// Only the lanes set in `candidates` count (bit i for lane i); `others` gets the lanes outside
// them that are hit.
[[gnu::always_inline]] inline int OccludingSphereLane(const SphereRay4& r, const SphereBlock& block,
                                                      int lanes, float tMax, uint32_t candidates,
                                                      uint32_t& others) {
    float tHit[4];
    const uint32_t mask = SphereBlockRoots(r, block, lanes, tMax, tHit);
    others = mask & ~candidates;
    return (mask & candidates) != 0 ? __builtin_ctz(mask & candidates) : -1;
}

[[gnu::always_inline]] inline int OccludingSphereLane(const SphereRay4& r, const SphereBlock& block,
                                                      int lanes, float tMax) {
    uint32_t others;
    return OccludingSphereLane(r, block, lanes, tMax, 0xfu, others);
}

}  // namespace rayfarm::render
