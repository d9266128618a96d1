#include "common/render/tile_order.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <numeric>

namespace rayfarm::render {
namespace {

TEST(SpreadTileOrder, IsEveryTileOnce) {
    for (auto [x, y] : {std::pair{1, 1}, {20, 15}, {7, 3}, {1, 9}, {33, 2}, {64, 64}}) {
        std::vector<int> order = SpreadTileOrder(x, y);
        std::sort(order.begin(), order.end());
        std::vector<int> all(size_t(x * y));
        std::iota(all.begin(), all.end(), 0);
        EXPECT_EQ(order, all) << x << "x" << y;
    }
    EXPECT_TRUE(SpreadTileOrder(0, 5).empty());
}

TEST(SpreadTileOrder, FirstFourTilesAreOnePerQuarter) {
    const std::vector<int> order = SpreadTileOrder(8, 8);
    ASSERT_GE(order.size(), 4u);
    std::vector<int> quarters;
    for (int i = 0; i < 4; ++i) {
        const int x = order[size_t(i)] % 8, y = order[size_t(i)] / 8;
        quarters.push_back((y / 4) * 2 + x / 4);
    }
    std::sort(quarters.begin(), quarters.end());
    EXPECT_EQ(quarters, (std::vector<int>{0, 1, 2, 3}));
}

// On a square power-of-two grid, the first 4^k tiles hold one tile of every cell of the
// 2^k x 2^k partition: the order is stratified at every scale.
TEST(SpreadTileOrder, EveryPrefixOfFourToTheKIsStratified) {
    const int side = 16;
    const std::vector<int> order = SpreadTileOrder(side, side);
    for (int cellsPerSide = 1; cellsPerSide <= side; cellsPerSide *= 2) {
        const int cell = side / cellsPerSide;
        std::vector<int> hits(size_t(cellsPerSide * cellsPerSide), 0);
        for (int i = 0; i < cellsPerSide * cellsPerSide; ++i) {
            const int x = order[size_t(i)] % side, y = order[size_t(i)] / side;
            ++hits[size_t((y / cell) * cellsPerSide + x / cell)];
        }
        EXPECT_TRUE(std::all_of(hits.begin(), hits.end(), [](int h) { return h == 1; }))
            << cellsPerSide << "x" << cellsPerSide;
    }
}

// What the order is for: from a tenth of the tiles on, the tiles done predict the work of
// the whole frame. Here a tile costs more the lower it is in the frame (a sky above a floor),
// or the further right, on a frame of no power-of-two shape (640x480 in 32-pixel tiles). In row
// order the first tenth would predict a sixth of the work for the first cost.
TEST(SpreadTileOrder, EveryPrefixPredictsTheWorkOfTheFrame) {
    const int tilesX = 20, tilesY = 15;
    const std::vector<int> order = SpreadTileOrder(tilesX, tilesY);
    const std::vector<std::function<double(int, int)>> costs = {
        [](int, int y) { return 1.0 + y; },
        [](int x, int) { return 1.0 + x; },
        [](int, int y) { return y > tilesY / 2 ? 5.0 : 1.0; },
    };
    for (size_t c = 0; c < costs.size(); ++c) {
        double total = 0;
        for (int i = 0; i < tilesX * tilesY; ++i) total += costs[c](i % tilesX, i / tilesX);
        double sum = 0;
        for (size_t prefix = 1; prefix <= order.size(); ++prefix) {
            const int tile = order[prefix - 1];
            sum += costs[c](tile % tilesX, tile / tilesX);
            if (prefix < order.size() / 10) continue;
            const double predicted = sum / double(prefix) * double(order.size());
            EXPECT_NEAR(predicted / total, 1.0, 0.2) << "cost " << c << ", prefix " << prefix;
        }
    }
}

}  // namespace
}  // namespace rayfarm::render
