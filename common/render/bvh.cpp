#include "common/render/bvh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <emmintrin.h>

#include "common/util/check.h"

namespace rayfarm::render {
namespace {

// A primitive during the build: its box and where it came from. The centroid is recomputed
// from the box when needed; storing it would cost more memory traffic than the two adds.
struct BuildItem {
    Vec3 lower;
    uint32_t index;
    Vec3 upper;

    Vec3 Centroid() const { return 0.5f * (lower + upper); }
};

constexpr int kMaxBins = 64;

// Four-float views of a BuildItem's corners, loaded without reading past it: `lower` with the
// corner in lanes 0-2 (lane 3 is the index's bits), `upper` in lanes 1-3 (lane 0 the index's).
// The odd lane is computed on and never read. Min and max take their operands in the order
// that gives glm::min / glm::max's results bit for bit (glm::min(x, y) is y < x ? y : x, which
// is minps(y, x)), signed zeros included, so the tree is the one scalar code builds.
// The index lane is cleared: as a float its bits are mostly a denormal, and arithmetic on
// denormals takes a slow microcode path (it made the build 1.8x slower).
__m128 LowerLanes(const BuildItem& item) {
    const __m128 keep = _mm_castsi128_ps(_mm_setr_epi32(-1, -1, -1, 0));
    return _mm_and_ps(_mm_loadu_ps(&item.lower.x), keep);
}
__m128 UpperLanes(const BuildItem& item) {
    const __m128 keep = _mm_castsi128_ps(_mm_setr_epi32(0, -1, -1, -1));
    return _mm_and_ps(_mm_loadu_ps(reinterpret_cast<const float*>(&item.index)), keep);
}

// A box accumulated in those lane layouts.
struct alignas(16) LaneBox {
    __m128 lower = _mm_set1_ps(kInfinity);   // lanes 0-2
    __m128 upper = _mm_set1_ps(-kInfinity);  // lanes 1-3

    void Extend(__m128 itemLower, __m128 itemUpper) {
        lower = _mm_min_ps(itemLower, lower);
        upper = _mm_max_ps(itemUpper, upper);
    }
    Bounds3 ToBounds() const {
        alignas(16) float lo[4], hi[4];
        _mm_store_ps(lo, lower);
        _mm_store_ps(hi, upper);
        return {Vec3(lo[0], lo[1], lo[2]), Vec3(hi[1], hi[2], hi[3])};
    }
};

struct Bin {
    LaneBox bounds;
    uint32_t count = 0;
};

// Maps a centroid coordinate to a bin. Used for binning and for partitioning, so that the two
// always agree on which side of a plane an item lies.
struct BinMapping {
    float lower = 0;
    float scale = 0;  // bins per unit; 0 when the axis cannot be split
    int bins = 0;

    int Of(float c) const { return std::min(int((c - lower) * scale), bins - 1); }
};

class Builder {
public:
    Builder(util::LargeVector<BuildItem>& items, util::LargeVector<BvhNode>& nodes,
            const BvhBuildOptions& options)
        : items_(items), nodes_(nodes), options_(options) {}

    int Depth() const { return depth_; }

    // Builds the subtree over items_[begin, end) and returns the index of its root node.
    uint32_t BuildNode(uint32_t begin, uint32_t end, int depth) {
        depth_ = std::max(depth_, depth);
        const uint32_t nodeIndex = uint32_t(nodes_.size());
        nodes_.emplace_back();

        Bounds3 bounds, centroidBounds;
        BoundsOf(begin, end, bounds, centroidBounds);
        nodes_[nodeIndex].lower = bounds.lower;
        nodes_[nodeIndex].upper = bounds.upper;

        const uint32_t count = end - begin;
        if (count == 1) return MakeLeaf(nodeIndex, begin, count);

        Split split;
        if (depth < Bvh::kMaxSahDepth) split = FindSahSplit(begin, end, bounds, centroidBounds);
        const bool small = count <= uint32_t(options_.maxLeafPrimitives);
        if (small && !(split.found && split.cost < float(count))) {
            return MakeLeaf(nodeIndex, begin, count);
        }

        int axis;
        const uint32_t middle = Partition(begin, end, split, centroidBounds, axis);
        RAYFARM_CHECK(middle > begin && middle < end);

        BuildNode(begin, middle, depth + 1);  // lands at nodeIndex + 1
        const uint32_t second = BuildNode(middle, end, depth + 1);
        nodes_[nodeIndex].offset = second;
        nodes_[nodeIndex].axis = uint8_t(axis);
        return nodeIndex;
    }

private:
    struct Split {
        bool found = false;
        int axis = 0;
        int lastLeftBin = 0;
        float cost = std::numeric_limits<float>::infinity();  // SAH, in primitive tests
        BinMapping mapping;
    };

    uint32_t MakeLeaf(uint32_t nodeIndex, uint32_t begin, uint32_t count) {
        nodes_[nodeIndex].offset = begin;
        nodes_[nodeIndex].count = uint16_t(count);
        return nodeIndex;
    }

    // The box of items_[begin, end) and the box of their centroids.
    void BoundsOf(uint32_t begin, uint32_t end, Bounds3& bounds, Bounds3& centroidBounds) const {
        LaneBox box, centroidBox;
        const __m128 half = _mm_set1_ps(0.5f);
        for (uint32_t i = begin; i < end; ++i) {
            const __m128 lower = LowerLanes(items_[i]);
            const __m128 upper = UpperLanes(items_[i]);
            box.Extend(lower, upper);
            // Centroid(): 0.5 * (lower + upper), with the upper corner moved to lanes 0-2.
            const __m128 centroid =
                _mm_mul_ps(half, _mm_add_ps(lower, _mm_shuffle_ps(upper, upper, 0x39)));
            centroidBox.Extend(centroid, _mm_shuffle_ps(centroid, centroid, 0x93));
        }
        bounds = box.ToBounds();
        centroidBounds = centroidBox.ToBounds();
    }

    // Reorders items_[begin, end) into the two children's and returns where the second
    // starts; `axis` is the one split along.
    uint32_t Partition(uint32_t begin, uint32_t end, const Split& split,
                       const Bounds3& centroidBounds, int& axis) {
        if (split.found) {
            axis = split.axis;
            const BinMapping mapping = split.mapping;
            const int lastLeftBin = split.lastLeftBin;
            BuildItem* first = items_.data() + begin;
            BuildItem* last = items_.data() + end;
            BuildItem* mid = std::partition(first, last, [&](const BuildItem& item) {
                return mapping.Of(item.Centroid()[axis]) <= lastLeftBin;
            });
            return uint32_t(mid - items_.data());
        }
        // No useful SAH plane (all centroids equal, or too deep): halve by count, which
        // bounds the depth of what follows by log2 of the count.
        axis = centroidBounds.LongestAxis();
        const uint32_t middle = begin + (end - begin) / 2;
        if (centroidBounds.upper[axis] > centroidBounds.lower[axis]) {
            const int along = axis;
            std::nth_element(items_.begin() + begin, items_.begin() + middle, items_.begin() + end,
                             [along](const BuildItem& a, const BuildItem& b) {
                                 const float ca = a.Centroid()[along];
                                 const float cb = b.Centroid()[along];
                                 return ca < cb || (ca == cb && a.index < b.index);
                             });
        }
        return middle;
    }

    // Bins the centroids along all three axes in one pass and sweeps each axis for the plane
    // of least cost traversal + (A_left N_left + A_right N_right) / A (MacDonald and Booth's
    // surface area heuristic; binning after Wald, "On fast Construction of SAH-based Bounding
    // Volume Hierarchies", 2007). Ties keep the first candidate: x before y before z, lower
    // planes first, so the result depends on nothing but the input.
    Split FindSahSplit(uint32_t begin, uint32_t end, const Bounds3& bounds,
                       const Bounds3& centroidBounds) {
        std::array<BinMapping, 3> mappings;
        Split best;
        if (!MapCentroids(centroidBounds, mappings)) return best;
        uint64_t usedBins[3] = {0, 0, 0};
        BinItems(begin, end, mappings, usedBins);
        const float area = bounds.SurfaceArea();
        for (int axis = 0; axis < 3; ++axis) {
            if (mappings[axis].scale == 0.0f) continue;
            SweepAxis(axis, mappings[axis], usedBins[axis], area, best);
        }
        return best;
    }

    // The bins of each axis over the centroids' extent; false if no axis can be split.
    bool MapCentroids(const Bounds3& centroidBounds, std::array<BinMapping, 3>& mappings) const {
        const int binCount = options_.bins;
        bool anyAxis = false;
        for (int axis = 0; axis < 3; ++axis) {
            const float extent = centroidBounds.upper[axis] - centroidBounds.lower[axis];
            const float scale = float(binCount) / extent;
            mappings[axis].lower = centroidBounds.lower[axis];
            mappings[axis].bins = binCount;
            if (extent > 0.0f && std::isfinite(scale)) {
                mappings[axis].scale = scale;
                anyAxis = true;
            }
        }
        return anyAxis;
    }

    // Puts items_[begin, end) into the scratch bins of every axis that can be split. Each bin
    // is reset when the node first puts an item in it (bit b of usedBins[axis]), so that a
    // node of a few items neither clears nor scans all 3 x binCount bins.
    void BinItems(uint32_t begin, uint32_t end, const std::array<BinMapping, 3>& mappings,
                  uint64_t (&usedBins)[3]) {
        static_assert(kMaxBins <= 64);
        auto& bins = bins_;
        for (uint32_t i = begin; i < end; ++i) {
            const BuildItem& item = items_[i];
            const Vec3 c = item.Centroid();
            for (int axis = 0; axis < 3; ++axis) {
                if (mappings[axis].scale == 0.0f) continue;
                const int b = mappings[axis].Of(c[axis]);
                Bin& bin = bins[axis][b];
                if (!((usedBins[axis] >> b) & 1u)) {
                    usedBins[axis] |= uint64_t(1) << b;
                    bin = Bin{};
                }
                bin.bounds.Extend(LowerLanes(item), UpperLanes(item));
                ++bin.count;
            }
        }
    }

    // Lowers `best` to the cheapest plane along `axis`, if cheaper. The sweep visits only
    // non-empty bins (usedMask). Every plane between two consecutive non-empty bins makes the
    // same partition with the same cost, and ties keep the lowest plane, the one just above
    // the lower bin: so this picks exactly the plane a sweep over all bins would (extending by
    // an empty box changes no bit), in far fewer steps for the many small nodes near the
    // leaves.
    void SweepAxis(int axis, const BinMapping& mapping, uint64_t usedMask, float area,
                   Split& best) const {
        const auto& axisBins = bins_[axis];
        std::array<int, kMaxBins> used;  // the non-empty bins, in increasing order
        int usedCount = 0;
        for (uint64_t mask = usedMask; mask != 0; mask &= mask - 1) {
            used[usedCount++] = __builtin_ctzll(mask);
        }
        // rightCost[k]: A * N of the used bins k .. usedCount-1.
        std::array<float, kMaxBins> rightCost;
        Bounds3 right;
        uint32_t count = 0;
        for (int k = usedCount - 1; k >= 1; --k) {
            right.Extend(axisBins[used[k]].bounds.ToBounds());
            count += axisBins[used[k]].count;
            rightCost[k] = right.SurfaceArea() * float(count);
        }
        Bounds3 left;
        count = 0;
        for (int k = 1; k < usedCount; ++k) {
            left.Extend(axisBins[used[k - 1]].bounds.ToBounds());
            count += axisBins[used[k - 1]].count;
            const float cost =
                options_.traversalCost + (left.SurfaceArea() * float(count) + rightCost[k]) / area;
            // A flat node (area 0) gives NaN costs; the first usable plane still splits.
            if (!best.found || cost < best.cost) {
                best.found = true;
                best.axis = axis;
                best.lastLeftBin = used[k - 1];
                best.cost = cost;
                best.mapping = mapping;
            }
        }
    }

    std::array<std::array<Bin, kMaxBins>, 3> bins_;  // FindSahSplit's scratch
    util::LargeVector<BuildItem>& items_;
    util::LargeVector<BvhNode>& nodes_;
    const BvhBuildOptions& options_;
    int depth_ = 0;
};

}  // namespace

std::vector<uint32_t> Bvh::Build(std::span<const Bounds3> bounds, const BvhBuildOptions& options) {
    RAYFARM_CHECK(options.bins >= 2 && options.bins <= kMaxBins);
    RAYFARM_CHECK(options.maxLeafPrimitives >= 1 && options.maxLeafPrimitives <= 0xffff);
    RAYFARM_CHECK(bounds.size() < size_t(std::numeric_limits<uint32_t>::max()));
    nodes_.clear();
    wide_.clear();
    rootBounds_ = {};
    depth_ = 0;
    if (bounds.empty()) return {};

    util::LargeVector<BuildItem> items(bounds.size());
    for (size_t i = 0; i < bounds.size(); ++i) {
        RAYFARM_CHECK(!bounds[i].Empty());
        items[i] = {bounds[i].lower, uint32_t(i), bounds[i].upper};
    }
    // A binary tree with one primitive or more per leaf has fewer than 2n nodes.
    nodes_.reserve(2 * bounds.size());
    Builder builder(items, nodes_, options);
    builder.BuildNode(0, uint32_t(items.size()), 0);
    depth_ = builder.Depth();
    RAYFARM_CHECK(depth_ < kStackSize);
    nodes_.shrink_to_fit();
    rootBounds_ = {nodes_[0].lower, nodes_[0].upper};
    wide_.clear();
    wide_.reserve(nodes_.size() / 2 + 1);
    Collapse(0);

    std::vector<uint32_t> order(items.size());
    for (size_t i = 0; i < items.size(); ++i) order[i] = items[i].index;
    return order;
}

void Bvh::SetSimd(TraversalSimd simd) {
    RAYFARM_CHECK(simd != TraversalSimd::kAvx || CpuHasAvx());
    simd_ = simd;
}

namespace {

// Gathers up to kBvhWidth descendants of a binary node by repeatedly opening the interior one with
// the largest surface area (the one a ray is most likely to enter; Wald et al. 2008). A leaf
// gathers itself. Returns how many slots it filled.
int GatherDescendants(const util::LargeVector<BvhNode>& nodes, uint32_t binary,
                      uint32_t (&slots)[kBvhWidth]) {
    int count = 0;
    if (nodes[binary].IsLeaf()) {
        slots[count++] = binary;
    } else {
        slots[count++] = binary + 1;
        slots[count++] = nodes[binary].offset;
    }
    while (count < kBvhWidth) {
        int widest = -1;
        float widestArea = -1.0f;
        for (int i = 0; i < count; ++i) {
            const BvhNode& node = nodes[slots[i]];
            if (node.IsLeaf()) continue;
            const float area = Bounds3{node.lower, node.upper}.SurfaceArea();
            if (area > widestArea) {
                widest = i;
                widestArea = area;
            }
        }
        if (widest < 0) break;
        const uint32_t opened = slots[widest];
        slots[widest] = opened + 1;
        slots[count++] = nodes[opened].offset;
    }
    return count;
}

}  // namespace

// Emits the gathered descendants of a binary node as one wide node and recurses into the
// interior ones, depth first. A leaf root becomes a wide root with a single leaf child.
// Returns the wide node's index.
uint32_t Bvh::Collapse(uint32_t binary) {
    uint32_t slots[kBvhWidth];
    const int count = GatherDescendants(nodes_, binary, slots);

    const uint32_t index = uint32_t(wide_.size());
    wide_.emplace_back();
    {
        WideBvhNode& node = wide_[index];
        for (int i = 0; i < kBvhWidth; ++i) {
            for (int axis = 0; axis < 3; ++axis) {
                const int lowerPlane = 2 * axis;  // then the upper one
                node.planes[lowerPlane][i] = kInfinity;
                node.planes[lowerPlane + 1][i] = -kInfinity;
            }
            node.child[i] = 0;
            node.count[i] = 0;
        }
    }
    for (int i = 0; i < count; ++i) {
        const BvhNode& child = nodes_[slots[i]];
        uint32_t childRef;
        uint8_t childCount = 0;
        if (child.IsLeaf()) {
            RAYFARM_CHECK(child.count <= 0xff);
            childRef = child.offset;
            childCount = uint8_t(child.count);
        } else {
            childRef = Collapse(slots[i]);
        }
        WideBvhNode& node = wide_[index];  // Collapse may have moved the array
        for (int axis = 0; axis < 3; ++axis) {
            const int lowerPlane = 2 * axis;  // then the upper one
            node.planes[lowerPlane][i] = child.lower[axis];
            node.planes[lowerPlane + 1][i] = child.upper[axis];
        }
        node.child[i] = childRef;
        node.count[i] = childCount;
    }
    return index;
}

}  // namespace rayfarm::render
