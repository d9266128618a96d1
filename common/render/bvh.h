#pragma once

// A bounding volume hierarchy over boxes, built with a binned surface area heuristic and
// traversed without recursion.
//
// Build: a binary tree in one flat array of 32-byte nodes in depth-first order (after
// pbrt-v4's LinearBVHNode). An interior node's first child is the node right after it and
// `offset` holds the index of its second child; a leaf has count > 0 and `offset` is the first
// of its `count` primitives, which the builder has made contiguous: Build returns which input
// primitive each leaf position holds, and the caller stores its primitives in that order.
// The binary tree is then collapsed into the tree the traversal walks: kBvhWidth children per
// node (WideBvhNode).
//
// Traversal: a fixed-size stack of (node, entry distance). At a node, the ray is tested against
// all children's boxes at once (SIMD, see TraversalSimd); the children it enters with t in
// (0, tMax) are visited nearest first (any-hit queries: in slot order), so hits found early
// shrink tMax and prune the rest. The slab test uses the precomputed inverse direction and
// widens each far distance by 1 + 2 gamma(3) (Ize, "Robust BVH Ray Traversal", JCGT 2013), so
// rounding never makes a ray miss a box it touches; NaNs from 0 * inf (a ray in a slab's
// plane) are dropped by the comparisons. The caller's leaf function tests primitives and may
// lower tMax (nearest hit) or stop the traversal (any hit).

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__)
#include <immintrin.h>
#define RAYFARM_BVH_AVX 1
#endif

#include "common/geometry/bounds.h"
#include "common/geometry/ray.h"
#include "common/render/traversal_simd.h"
#include "common/util/huge_page_allocator.h"

namespace rayfarm::render {

struct BvhNode {
    Vec3 lower;
    uint32_t offset = 0;  // leaf: first primitive; interior: index of the second child
    Vec3 upper;
    uint16_t count = 0;  // primitives in a leaf; 0 for an interior node
    uint8_t axis = 0;    // split axis of an interior node
    uint8_t unused = 0;

    bool IsLeaf() const { return count > 0; }
};
static_assert(sizeof(BvhNode) == 32, "two nodes per 64-byte cache line");

// Children per node of the tree the traversal walks.
inline constexpr int kBvhWidth = 8;

// The tree the traversal walks: the binary tree collapsed to eight children per node (Wald,
// Benthin and Boulos, "Getting Rid of Packets", 2008; Embree's BVH8). The children's boxes are
// stored plane by plane, [plane][child] with planes lower x, upper x, lower y, upper y, lower z,
// upper z, so that SIMD operations handle one plane of all the children at once. A slot with
// no child has an empty box (lower +inf, upper -inf), which no ray enters.
struct alignas(64) WideBvhNode {
    float planes[6][kBvhWidth];
    uint32_t child[kBvhWidth];  // interior child: its node index; leaf child: its first primitive
    uint8_t count[kBvhWidth];   // primitives of a leaf child; 0 for an interior child or none
    uint32_t unused[6] = {};
};
static_assert(sizeof(WideBvhNode) == 256, "four cache lines per node");

// The defaults are what the tracer builds with (Geometry::Build), so that the BVH's tests test
// the tree that renders.
struct BvhBuildOptions {
    int bins = 32;               // SAH candidate planes per axis are bins - 1
    int maxLeafPrimitives = 8;   // a larger node is always split
    float traversalCost = 3.0f;  // of visiting a node, relative to one primitive test
};

class Bvh {
public:
    // Longest root-to-leaf path the traversal stack can hold; the builder stays below it by
    // switching from SAH to median splits (which halve the count) at kMaxSahDepth.
    static constexpr int kStackSize = 128;
    static constexpr int kMaxSahDepth = 64;
    // A wide node visit leaves up to kBvhWidth - 1 entries on the stack, and wide nodes are no
    // deeper than binary ones.
    static constexpr int kWideStackSize = (kBvhWidth - 1) * kStackSize + kBvhWidth;

    // Builds over one box per primitive and returns the leaf order: leaf position i holds the
    // primitive bounds[order[i]]. Every box must be non-empty and finite (the caller leaves
    // out primitives that can never be hit). Deterministic: the same boxes in the same order
    // give the same tree.
    std::vector<uint32_t> Build(std::span<const Bounds3> bounds,
                                const BvhBuildOptions& options = {});

    // The binary tree as built, for inspection; empty after ReleaseBinaryNodes.
    const util::LargeVector<BvhNode>& Nodes() const { return nodes_; }
    const util::LargeVector<WideBvhNode>& WideNodes() const { return wide_; }
    // Frees the binary tree, which the traversal does not use.
    void ReleaseBinaryNodes() { nodes_ = {}; }
    Bounds3 RootBounds() const { return rootBounds_; }
    // Replaces each leaf's reference (its first primitive in leaf order, as built) with
    // remap(first, count), visiting leaves in node order; Traverse then hands the leaf function
    // that reference. For a caller that re-lays its primitives out per leaf.
    template <typename Remap>
    void RemapLeaves(Remap&& remap) {
        for (WideBvhNode& node : wide_) {
            for (int i = 0; i < kBvhWidth; ++i) {
                if (node.count[i] > 0) node.child[i] = remap(node.child[i], node.count[i]);
            }
        }
    }
    // Calls leaf(first, count) for each leaf in the order RemapLeaves visits them.
    template <typename Visit>
    void ForEachLeaf(Visit&& visit) const {
        for (const WideBvhNode& node : wide_) {
            for (int i = 0; i < kBvhWidth; ++i) {
                if (node.count[i] > 0) visit(node.child[i], uint32_t(node.count[i]));
            }
        }
    }
    int Depth() const { return depth_; }

    // Calls leaf(first, count, tMax) for every leaf whose box the ray enters with t in
    // (0, tMax), nearest child first, ignoring ray.tMax. The leaf function may lower tMax (it
    // gets this same float&); returning true stops the traversal, and Traverse returns true.
    // kAnyHit: the caller stops at the first hit, so the order of visits cannot change the
    // answer and entered children are pushed unsorted.
    template <bool kAnyHit = false, typename LeafFunction>
    bool Traverse(const Ray& ray, float& tMax, LeafFunction&& leaf) const;
    // Two nearest-hit traversals (kAnyHit false) in one loop, a step of each in turn: each ray
    // visits exactly the leaves, in exactly the order, that Traverse would give it, while its
    // loads and divisions overlap the other's. For independent rays, such as a pixel's
    // camera rays.
    template <typename LeafA, typename LeafB>
    void TraversePair(const Ray& a, float& tMaxA, LeafA&& leafA, const Ray& b, float& tMaxB,
                      LeafB&& leafB) const;

    // The node test's instructions (DefaultTraversalSimd unless set); the answers are the
    // same either way. Asking for AVX on a CPU without it is a programming error.
    TraversalSimd Simd() const { return simd_; }
    void SetSimd(TraversalSimd simd);

private:
    uint32_t Collapse(uint32_t binary);
    // The traversal with the node test of `Boxes`, inlined whole into the two entry points
    // below so that the AVX one is compiled for AVX throughout (gnu::flatten).
    // An entry of a traversal's stack: a node or leaf to visit, and where the ray enters its
    // box. The stack keeps the nearest on top.
    struct Entry {
        uint32_t child;
        uint32_t count;  // > 0: a leaf
        float t;
    };
    enum class Step { kGoOn, kDone, kStopped };  // kStopped: the leaf function returned true
    // One step of a traversal: visits `current` (a leaf, or a node whose entered children it
    // queues on `stack`) and moves `current` to the next entry. The stack and the current
    // entry are the caller's own variables, which the compiler keeps in registers.
    // Inlined by the flattened entry points.
    template <typename Boxes, bool kAnyHit, typename LeafFunction>
    Step Advance(const typename Boxes::RayData& boxRay, Entry* stack, int& size, Entry& current,
                 float& tMax, LeafFunction& leaf) const;
    template <typename Boxes, bool kAnyHit, typename LeafFunction>
    bool TraverseWith(const Ray& ray, float& tMax, LeafFunction&& leaf) const;
    template <typename Boxes, typename LeafA, typename LeafB>
    void TraversePairWith(const Ray& a, float& tMaxA, LeafA& leafA, const Ray& b, float& tMaxB,
                          LeafB& leafB) const;
    template <typename LeafA, typename LeafB>
    [[gnu::flatten]] void TraversePairSse(const Ray& a, float& tMaxA, LeafA& leafA, const Ray& b,
                                          float& tMaxB, LeafB& leafB) const;
    template <bool kAnyHit, typename LeafFunction>
    [[gnu::flatten]] bool TraverseSse(const Ray& ray, float& tMax, LeafFunction&& leaf) const;
#if RAYFARM_BVH_AVX
    template <bool kAnyHit, typename LeafFunction>
    [[gnu::target("avx"), gnu::flatten]] bool TraverseAvx(const Ray& ray, float& tMax,
                                                          LeafFunction&& leaf) const;
    template <typename LeafA, typename LeafB>
    [[gnu::target("avx"), gnu::flatten]] void TraversePairAvx(const Ray& a, float& tMaxA,
                                                              LeafA& leafA, const Ray& b,
                                                              float& tMaxB, LeafB& leafB) const;
#endif

    util::LargeVector<BvhNode> nodes_;
    util::LargeVector<WideBvhNode> wide_;
    Bounds3 rootBounds_;
    int depth_ = 0;
    TraversalSimd simd_ = DefaultTraversalSimd();
};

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

template <bool kAnyHit, typename LeafFunction>
bool Bvh::Traverse(const Ray& ray, float& tMax, LeafFunction&& leaf) const {
    if (wide_.empty()) return false;
#if RAYFARM_BVH_AVX
    if (simd_ == TraversalSimd::kAvx) return TraverseAvx<kAnyHit>(ray, tMax, leaf);
#endif
    return TraverseSse<kAnyHit>(ray, tMax, leaf);
}

template <bool kAnyHit, typename LeafFunction>
bool Bvh::TraverseSse(const Ray& ray, float& tMax, LeafFunction&& leaf) const {
    return TraverseWith<detail::SseBoxes, kAnyHit>(ray, tMax, leaf);
}

#if RAYFARM_BVH_AVX
template <bool kAnyHit, typename LeafFunction>
bool Bvh::TraverseAvx(const Ray& ray, float& tMax, LeafFunction&& leaf) const {
    return TraverseWith<detail::AvxBoxes, kAnyHit>(ray, tMax, leaf);
}
#endif

template <typename LeafA, typename LeafB>
void Bvh::TraversePair(const Ray& a, float& tMaxA, LeafA&& leafA, const Ray& b, float& tMaxB,
                       LeafB&& leafB) const {
    if (wide_.empty()) return;
#if RAYFARM_BVH_AVX
    if (simd_ == TraversalSimd::kAvx) return TraversePairAvx(a, tMaxA, leafA, b, tMaxB, leafB);
#endif
    TraversePairSse(a, tMaxA, leafA, b, tMaxB, leafB);
}

template <typename LeafA, typename LeafB>
void Bvh::TraversePairSse(const Ray& a, float& tMaxA, LeafA& leafA, const Ray& b, float& tMaxB,
                          LeafB& leafB) const {
    TraversePairWith<detail::SseBoxes>(a, tMaxA, leafA, b, tMaxB, leafB);
}

#if RAYFARM_BVH_AVX
template <typename LeafA, typename LeafB>
void Bvh::TraversePairAvx(const Ray& a, float& tMaxA, LeafA& leafA, const Ray& b, float& tMaxB,
                          LeafB& leafB) const {
    TraversePairWith<detail::AvxBoxes>(a, tMaxA, leafA, b, tMaxB, leafB);
}
#endif

template <typename Boxes, bool kAnyHit, typename LeafFunction>
bool Bvh::TraverseWith(const Ray& ray, float& tMax, LeafFunction&& leaf) const {
    const typename Boxes::RayData boxRay{detail::SlabRay(ray)};
    Entry stack[kWideStackSize];
    int size = 0;
    Entry current{0, 0, 0.0f};
    for (;;) {
        const Step step = Advance<Boxes, kAnyHit>(boxRay, stack, size, current, tMax, leaf);
        if (step != Step::kGoOn) return step == Step::kStopped;
    }
}

template <typename Boxes, typename LeafA, typename LeafB>
void Bvh::TraversePairWith(const Ray& a, float& tMaxA, LeafA& leafA, const Ray& b, float& tMaxB,
                           LeafB& leafB) const {
    const typename Boxes::RayData boxRayA{detail::SlabRay(a)}, boxRayB{detail::SlabRay(b)};
    Entry stackA[kWideStackSize], stackB[kWideStackSize];
    int sizeA = 0, sizeB = 0;
    Entry currentA{0, 0, 0.0f}, currentB{0, 0, 0.0f};
    const auto stepA = [&] {
        return Advance<Boxes, false>(boxRayA, stackA, sizeA, currentA, tMaxA, leafA);
    };
    const auto stepB = [&] {
        return Advance<Boxes, false>(boxRayB, stackB, sizeB, currentB, tMaxB, leafB);
    };
    Step stateA = Step::kGoOn, stateB = Step::kGoOn;
    while (stateA == Step::kGoOn && stateB == Step::kGoOn) {
        stateA = stepA();
        stateB = stepB();
    }
    while (stateA == Step::kGoOn) stateA = stepA();
    while (stateB == Step::kGoOn) stateB = stepB();
}

template <typename Boxes, bool kAnyHit, typename LeafFunction>
Bvh::Step Bvh::Advance(const typename Boxes::RayData& boxRay, Entry* stack, int& size,
                       Entry& current, float& tMax, LeafFunction& leaf) const {
    const WideBvhNode* nodes = wide_.data();
    if (current.count > 0) {
        if (leaf(current.child, current.count, tMax)) return Step::kStopped;
    } else {
        const WideBvhNode& node = nodes[current.child];
        alignas(32) float tEntry[kBvhWidth];
        uint32_t mask = Boxes::Enter(node, boxRay, tMax, tEntry);
        if (mask != 0) {
            const int first = __builtin_ctz(mask);
            mask &= mask - 1;
            if (mask == 0) {
                // One child entered, the most common case: visit it without the stack.
                current = {node.child[first], node.count[first], tEntry[first]};
                return Step::kGoOn;
            }
            const int second = __builtin_ctz(mask);
            if ((mask & (mask - 1)) == 0) {
                // Two: the one popped first below is visited at once and the other pushed, as
                // the general case would order them (nearer first, a tie to the later slot;
                // any hit: the later slot).
                Entry a{node.child[first], node.count[first], tEntry[first]};
                Entry b{node.child[second], node.count[second], tEntry[second]};
                if (!kAnyHit && a.t < b.t) std::swap(a, b);
                if (a.count == 0) detail::Prefetch(&nodes[a.child]);
                stack[size++] = a;
                current = b;
                return Step::kGoOn;
            }
            // Push every entered child, sorted so that the nearest is on top (at most eight:
            // an insertion sort). Ties keep slot order. Interior children are prefetched: most
            // will be visited, and their loads are what traversal waits on.
            const int base = size;
            for (int i = first;;) {
                const Entry e{node.child[i], node.count[i], tEntry[i]};
                if (e.count == 0) detail::Prefetch(&nodes[e.child]);
                int k = size++;
                while (!kAnyHit && k > base && stack[k - 1].t < e.t) {
                    stack[k] = stack[k - 1];
                    --k;
                }
                stack[k] = e;
                if (mask == 0) break;
                i = __builtin_ctz(mask);
                mask &= mask - 1;
            }
            current = stack[--size];  // the nearest, entered before tMax
            return Step::kGoOn;
        }
    }
    // Pop the nearest entry that still starts before tMax; the others cannot hold a hit
    // nearer than the one found (their boxes start beyond it).
    for (;;) {
        if (size == 0) return Step::kDone;
        current = stack[--size];
        if (current.t <= tMax) return Step::kGoOn;
    }
}

}  // namespace rayfarm::render
