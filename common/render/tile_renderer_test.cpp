#include "common/render/tile_renderer.h"

#include <gtest/gtest.h>

#include "common/render/filter.h"
#include "common/render/tile.h"

namespace rayfarm::render {
namespace {

RenderSettings SettingsOf(int width, int height, int tileSize, int samplesPerAxis,
                          FilterKind filter) {
    RenderSettings s;
    s.width = width;
    s.height = height;
    s.tileSize = tileSize;
    s.samplesPerAxis = samplesPerAxis;
    s.filter = filter;
    return s;
}

// What TileRenderer::Render ships for a tile, counted the way it fills its vectors.
uint64_t ResultColors(const FrameLayout& layout, int tileIndex) {
    const TileRect r = layout.Tile(tileIndex);
    uint64_t colors = 0;
    for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) colors += layout.IsInterior(r, x, y) ? 1 : 0;
    }
    layout.ForEachBorderPartial(r, [&](int, int, int) { ++colors; });
    return colors;
}

// A worker refuses what it cannot afford on this estimate, so it must never fall short of
// what any tile of the frame holds.
TEST(TileMemoryTest, BoundsTheResultOfEveryTileAndCountsTheSampleGridExactly) {
    for (const FilterKind kind : {FilterKind::kGaussian, FilterKind::kBox}) {
        for (const int tileSize : {1, 2, 3, 7, 16, 40}) {
            for (const int n : {1, 3}) {
                const RenderSettings s = SettingsOf(37, 23, tileSize, n, kind);
                const Filter filter(kind, n, s.filterSigma);
                const FrameLayout layout(s.width, s.height, s.tileSize, filter);
                const TileMemory memory = TileMemoryOf(s);
                const uint64_t w = uint64_t(std::min(tileSize, s.width));
                const uint64_t h = uint64_t(std::min(tileSize, s.height));
                EXPECT_EQ(memory.sampleGridBytes, w * h * uint64_t(n * n) * sizeof(Color));
                for (int t = 0; t < layout.tileCount(); ++t) {
                    EXPECT_LE(ResultColors(layout, t) * sizeof(Color), memory.resultBytes)
                        << "tile " << t << " of size " << tileSize;
                }
                EXPECT_GE(memory.renderBytes(), memory.sampleGridBytes + memory.resultBytes);
            }
        }
    }
}

// The hostile job that used to end in std::bad_alloc: in range of every wire check, it needs
// far more than any machine has, and the estimate says so without overflowing.
TEST(TileMemoryTest, AHugeTileWithManySamplesNeedsHundredsOfGigabytes) {
    const TileMemory memory = TileMemoryOf(SettingsOf(4096, 4096, 4096, 64, FilterKind::kGaussian));
    EXPECT_EQ(memory.sampleGridBytes, uint64_t(4096) * 4096 * 64 * 64 * 12);
    EXPECT_GT(memory.renderBytes(), uint64_t(768) << 30);
}

}  // namespace
}  // namespace rayfarm::render
