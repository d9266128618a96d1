#pragma once

// The two node layouts of the BVH (bvh.h): the binary tree the builder makes, and the wide
// tree the traversal walks.

#include <cstdint>

#include "common/geometry/vec.h"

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

}  // namespace rayfarm::render
