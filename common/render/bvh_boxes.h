#pragma once

// The BVH traversal's box tests (bvh.h): one ray against one binary node's box, and against
// all the boxes of a wide node at once with SSE or AVX. Inline and header-only on purpose:
// Bvh's flattened traversal entry points inline them whole (the AVX one compiled for AVX
// throughout), which a call into another object file would prevent.

#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__)
#include <immintrin.h>
#define RAYFARM_BVH_AVX 1
#endif

#include "common/geometry/ray.h"
#include "common/render/bvh_node.h"

namespace rayfarm::render {

namespace detail {

// 1 + 2 gamma(3), gamma(n) = n u / (1 - n u), u = 2^-24: Ize's bound on the relative error of
// a slab distance, applied to the far one. That is 1 + 6u (1 + O(u)), just above 1 + 3 ulp(1);
// the float above it is 1 + 4 ulp(1).
inline constexpr float kSlabFarScale = 1.0f + 4.0f * 1.1920928955078125e-7f;

inline bool EntersBox(const BvhNode& node, const Vec3& origin, const Vec3& invDirection,
                      uint32_t negative, float tMax) {
    float t0 = 0.0f;
    float t1 = tMax;
    for (int axis = 0; axis < 3; ++axis) {
        const bool flip = (negative >> axis) & 1u;
        const float nearPlane = flip ? node.upper[axis] : node.lower[axis];
        const float farPlane = flip ? node.lower[axis] : node.upper[axis];
        const float tNear = (nearPlane - origin[axis]) * invDirection[axis];
        const float tFar = (farPlane - origin[axis]) * invDirection[axis] * kSlabFarScale;
        // Written so that a NaN distance leaves the interval as it was.
        t0 = tNear > t0 ? tNear : t0;
        t1 = tFar < t1 ? tFar : t1;
    }
    return t0 <= t1;
}

// Four floats processed together: SSE where the compiler has it (every x86-64 does), else a
// loop the compiler may vectorise. Both compute the same IEEE operations lane by lane.
#if defined(__SSE2__)
struct Lanes {
    __m128 v;
    Lanes() = default;
    explicit Lanes(__m128 x) : v(x) {}
    explicit Lanes(float x) : v(_mm_set1_ps(x)) {}
    static Lanes Load(const float* p) { return Lanes(_mm_load_ps(p)); }
    void Store(float* p) const { _mm_store_ps(p, v); }
    friend Lanes operator-(Lanes a, Lanes b) { return Lanes(_mm_sub_ps(a.v, b.v)); }
    friend Lanes operator*(Lanes a, Lanes b) { return Lanes(_mm_mul_ps(a.v, b.v)); }
    // maxps/minps return the second operand when either is NaN: a NaN distance in `a` leaves
    // the interval `b` as it was.
    friend Lanes Max(Lanes a, Lanes b) { return Lanes(_mm_max_ps(a.v, b.v)); }
    friend Lanes Min(Lanes a, Lanes b) { return Lanes(_mm_min_ps(a.v, b.v)); }
    friend uint32_t LessEqualMask(Lanes a, Lanes b) {
        return uint32_t(_mm_movemask_ps(_mm_cmple_ps(a.v, b.v)));
    }
};
#else
struct Lanes {
    float v[4];
    Lanes() = default;
    explicit Lanes(float x) : v{x, x, x, x} {}
    static Lanes Load(const float* p) { return Lanes{{p[0], p[1], p[2], p[3]}}; }
    void Store(float* p) const {
        for (int i = 0; i < 4; ++i) p[i] = v[i];
    }
    friend Lanes operator-(Lanes a, Lanes b) {
        for (int i = 0; i < 4; ++i) a.v[i] -= b.v[i];
        return a;
    }
    friend Lanes operator*(Lanes a, Lanes b) {
        for (int i = 0; i < 4; ++i) a.v[i] *= b.v[i];
        return a;
    }
    friend Lanes Max(Lanes a, Lanes b) {
        for (int i = 0; i < 4; ++i) b.v[i] = a.v[i] > b.v[i] ? a.v[i] : b.v[i];
        return b;
    }
    friend Lanes Min(Lanes a, Lanes b) {
        for (int i = 0; i < 4; ++i) b.v[i] = a.v[i] < b.v[i] ? a.v[i] : b.v[i];
        return b;
    }
    friend uint32_t LessEqualMask(Lanes a, Lanes b) {
        uint32_t mask = 0;
        for (int i = 0; i < 4; ++i) mask |= (a.v[i] <= b.v[i] ? 1u : 0u) << i;
        return mask;
    }
};
#endif

// Asks for the cache lines of a wide node ahead of its visit.
inline void Prefetch(const WideBvhNode* node) {
    const char* bytes = reinterpret_cast<const char*>(node);
    for (size_t line = 0; line < sizeof(WideBvhNode); line += 64) __builtin_prefetch(bytes + line);
}

// A ray's slab-test values: its origin, 1 / direction, and which plane of each axis it meets
// first (upper where the direction is negative).
struct SlabRay {
    Vec3 origin;
    Vec3 invDirection;
    int nearX, nearY, nearZ;  // plane rows of WideBvhNode::planes

    explicit SlabRay(const Ray& ray)
        : origin(ray.origin),
          invDirection(1.0f / ray.direction),
          nearX(invDirection.x < 0.0f ? 1 : 0),
          nearY(invDirection.y < 0.0f ? 3 : 2),
          nearZ(invDirection.z < 0.0f ? 5 : 4) {}
};

// The node test: which children the ray enters with t in (0, tMax), by the same arithmetic per
// box as a scalar slab test, (plane - o) * (1 / d), the far distance widened by kSlabFarScale,
// max/min dropping a NaN distance; tEntry gets where it enters each. Four boxes at a time.
struct SseBoxes {
    struct Ray4 {
        Lanes ox, oy, oz, ix, iy, iz;
        int nearX, nearY, nearZ;
        explicit Ray4(const SlabRay& r)
            : ox(r.origin.x),
              oy(r.origin.y),
              oz(r.origin.z),
              ix(r.invDirection.x),
              iy(r.invDirection.y),
              iz(r.invDirection.z),
              nearX(r.nearX),
              nearY(r.nearY),
              nearZ(r.nearZ) {}
    };
    using RayData = Ray4;

    static uint32_t Enter(const WideBvhNode& node, const Ray4& r, float tMax, float* tEntry) {
        const Lanes farScale(kSlabFarScale), zero(0.0f), tMaxLanes(tMax);
        uint32_t mask = 0;
        for (int group = 0; group < kBvhWidth; group += 4) {
            const auto plane = [&](int p) { return Lanes::Load(&node.planes[p][group]); };
            const Lanes t0 =
                Max((plane(r.nearZ) - r.oz) * r.iz,
                    Max((plane(r.nearY) - r.oy) * r.iy, Max((plane(r.nearX) - r.ox) * r.ix, zero)));
            const Lanes t1 =
                Min((plane(9 - r.nearZ) - r.oz) * r.iz * farScale,
                    Min((plane(5 - r.nearY) - r.oy) * r.iy * farScale,
                        Min((plane(1 - r.nearX) - r.ox) * r.ix * farScale, tMaxLanes)));
            mask |= LessEqualMask(t0, t1) << group;
            t0.Store(&tEntry[group]);
        }
        return mask;
    }
};

#if RAYFARM_BVH_AVX
// The same node test eight boxes at a time: the same operations in the same order on the same
// values (vmaxps/vminps drop a NaN in their first operand as maxps/minps do).
struct AvxBoxes {
    struct Ray8 {
        __m256 ox, oy, oz, ix, iy, iz;
        int nearX, nearY, nearZ;
        [[gnu::target("avx")]] explicit Ray8(const SlabRay& r)
            : ox(_mm256_set1_ps(r.origin.x)),
              oy(_mm256_set1_ps(r.origin.y)),
              oz(_mm256_set1_ps(r.origin.z)),
              ix(_mm256_set1_ps(r.invDirection.x)),
              iy(_mm256_set1_ps(r.invDirection.y)),
              iz(_mm256_set1_ps(r.invDirection.z)),
              nearX(r.nearX),
              nearY(r.nearY),
              nearZ(r.nearZ) {}
    };
    using RayData = Ray8;

    // (plane - o) * (1 / d) for eight boxes' planes.
    [[gnu::target("avx"), gnu::always_inline]] static __m256 Slab(const float* plane, __m256 o,
                                                                  __m256 inv) {
        return _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(plane), o), inv);
    }

    [[gnu::target("avx")]] static uint32_t Enter(const WideBvhNode& node, const Ray8& r, float tMax,
                                                 float* tEntry) {
        static_assert(kBvhWidth == 8);
        const __m256 farScale = _mm256_set1_ps(kSlabFarScale);
        const __m256 t0 = _mm256_max_ps(
            Slab(node.planes[r.nearZ], r.oz, r.iz),
            _mm256_max_ps(
                Slab(node.planes[r.nearY], r.oy, r.iy),
                _mm256_max_ps(Slab(node.planes[r.nearX], r.ox, r.ix), _mm256_setzero_ps())));
        const __m256 t1 = _mm256_min_ps(
            _mm256_mul_ps(Slab(node.planes[9 - r.nearZ], r.oz, r.iz), farScale),
            _mm256_min_ps(
                _mm256_mul_ps(Slab(node.planes[5 - r.nearY], r.oy, r.iy), farScale),
                _mm256_min_ps(_mm256_mul_ps(Slab(node.planes[1 - r.nearX], r.ox, r.ix), farScale),
                              _mm256_set1_ps(tMax))));
        _mm256_store_ps(tEntry, t0);
        return uint32_t(_mm256_movemask_ps(_mm256_cmp_ps(t0, t1, _CMP_LE_OQ)));
    }
};
#endif

}  // namespace detail

}  // namespace rayfarm::render
