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
//
// The node layouts are in bvh_node.h and the SIMD box tests in bvh_boxes.h; the traversal's
// hot loop stays here, inline, in the header: every caller's leaf function is inlined into it.

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "common/geometry/bounds.h"
#include "common/geometry/ray.h"
#include "common/render/bvh_boxes.h"
#include "common/render/bvh_node.h"
#include "common/render/traversal_simd.h"
#include "common/util/huge_page_allocator.h"

namespace rayfarm::render {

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
