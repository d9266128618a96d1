#include "common/render/tile_order.h"

#include <cstddef>
#include <utility>

namespace rayfarm::render {
namespace {

struct Block {
    int x0, y0, x1, y1;  // tiles [x0, x1) x [y0, y1)
};

// Merges the orders of a block's two halves so that each half gets its fair share of every
// prefix: a's j-th tile goes at (j + 1/2) / |a| of the way, b's likewise, a first on a tie.
// Two halves of equal size alternate, a b a b, which on a power-of-two grid is the classic
// bit-reversal order.
std::vector<int> FairMerge(const std::vector<int>& a, const std::vector<int>& b) {
    std::vector<int> merged;
    merged.reserve(a.size() + b.size());
    size_t i = 0, j = 0;
    while (i < a.size() || j < b.size()) {
        // (2i + 1) / 2|a| <= (2j + 1) / 2|b|, in integers.
        const bool takeA =
            j == b.size() || (i < a.size() && (2 * i + 1) * b.size() <= (2 * j + 1) * a.size());
        merged.push_back(takeA ? a[i++] : b[j++]);
    }
    return merged;
}

// The block split in halves across its longer side, each half ordered the same way, the two
// orders merged fairly: every prefix of the result is spread over both halves, and so, one
// level down, over all four quarters, and so on. Which half leads alternates with the depth,
// so that the first tiles of a block are not all in its top-left corner (which would bias an
// early estimate of the work towards the top-left of the frame).
std::vector<int> OrderOf(const Block& block, int tilesX, int depth = 0) {
    const int w = block.x1 - block.x0, h = block.y1 - block.y0;
    if (w == 1 && h == 1) return {block.y0 * tilesX + block.x0};
    Block first = block, second = block;
    if (w >= h) {
        first.x1 = second.x0 = block.x0 + w / 2;
    } else {
        first.y1 = second.y0 = block.y0 + h / 2;
    }
    if (depth % 2 == 1) std::swap(first, second);
    return FairMerge(OrderOf(first, tilesX, depth + 1), OrderOf(second, tilesX, depth + 1));
}

}  // namespace

std::vector<int> SpreadTileOrder(int tilesX, int tilesY) {
    if (tilesX <= 0 || tilesY <= 0) return {};
    return OrderOf({0, 0, tilesX, tilesY}, tilesX);
}

}  // namespace rayfarm::render
