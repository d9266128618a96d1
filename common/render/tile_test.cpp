#include "common/render/tile.h"

#include <gtest/gtest.h>

#include <map>
#include <tuple>
#include <vector>

#include "common/render/filter.h"
#include "common/render/reconstruction.h"

namespace rayfarm::render {
namespace {

bool Contains(const TileRect& r, int x, int y) {
    return x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1;
}

TEST(FrameLayout, TilesCoverTheFrameOnceInRowMajorOrderClippedAtTheEdges) {
    const Filter filter(FilterKind::kGaussian, 4, 0.5f);
    const FrameLayout layout(10, 7, 4, filter);
    EXPECT_EQ(layout.tilesX(), 3);
    EXPECT_EQ(layout.tilesY(), 2);
    EXPECT_EQ(layout.tileCount(), 6);
    EXPECT_EQ(layout.Tile(1), (TileRect{4, 0, 8, 4}));
    EXPECT_EQ(layout.Tile(2), (TileRect{8, 0, 10, 4}));  // clipped on the right
    EXPECT_EQ(layout.Tile(5), (TileRect{8, 4, 10, 7}));  // and at the bottom
    for (int y = 0; y < 7; ++y) {
        for (int x = 0; x < 10; ++x) {
            int holders = 0;
            for (int t = 0; t < layout.tileCount(); ++t) holders += Contains(layout.Tile(t), x, y);
            EXPECT_EQ(holders, 1) << x << "," << y;
            EXPECT_TRUE(Contains(layout.Tile(layout.TileIndexOf(x, y)), x, y)) << x << "," << y;
        }
    }
}

TEST(FrameLayout, BoxFilterLeavesNoBandPixelsAndNoPartials) {
    const Filter box(FilterKind::kBox, 4, 0.5f);
    const FrameLayout layout(9, 9, 4, box);
    int visits = 0;
    for (int t = 0; t < layout.tileCount(); ++t) {
        layout.ForEachBorderPartial(layout.Tile(t), [&](int, int, int) { ++visits; });
    }
    EXPECT_EQ(visits, 0);
    for (int y = 0; y < 9; ++y) {
        for (int x = 0; x < 9; ++x) EXPECT_FALSE(layout.IsBand(x, y)) << x << "," << y;
    }
}

// Band pixels are the tile edge pixels that face a neighbour tile; edge pixels on the image
// border face nothing and stay interior.
TEST(FrameLayout, BandPixelsAreTheEdgesThatFaceANeighbourTile) {
    const Filter filter(FilterKind::kGaussian, 4, 0.5f);
    const FrameLayout layout(8, 8, 4, filter);
    EXPECT_FALSE(layout.IsBand(0, 0));  // the image's corner
    EXPECT_FALSE(layout.IsBand(1, 1));
    EXPECT_FALSE(layout.IsBand(0, 2));  // left edge of the image
    EXPECT_TRUE(layout.IsBand(3, 0));   // faces the tile on the right
    EXPECT_TRUE(layout.IsBand(1, 3));   // faces the tile below
    EXPECT_TRUE(layout.IsBand(3, 3));
    EXPECT_TRUE(layout.IsBand(4, 4));
    EXPECT_FALSE(layout.IsBand(7, 7));
    EXPECT_FALSE(layout.IsBand(6, 5));
}

// The assembler's contract: over all tiles, every band pixel gets exactly one partial for
// each of its source pixels inside the image, from the tile that holds the source pixel, and
// each tile names them row-major by band pixel, then in kNeighbourhood order.
// The assembler copies interiors row by row from InteriorOf: it must hold exactly the pixels
// IsInterior names, for any frame, tile size and filter.
TEST(FrameLayout, InteriorOfIsTheRectangleOfTheInteriorPixels) {
    for (FilterKind kind : {FilterKind::kGaussian, FilterKind::kBox}) {
        const Filter filter(kind, 4, 0.5f);
        for (auto [w, h, tile] :
             {std::tuple{37, 23, 8}, {32, 32, 32}, {9, 5, 1}, {10, 7, 2}, {33, 17, 3}, {1, 1, 4}}) {
            const FrameLayout layout(w, h, tile, filter);
            for (int t = 0; t < layout.tileCount(); ++t) {
                const TileRect rect = layout.Tile(t);
                const TileRect inner = layout.InteriorOf(rect);
                for (int y = rect.y0; y < rect.y1; ++y) {
                    for (int x = rect.x0; x < rect.x1; ++x) {
                        const bool inside =
                            x >= inner.x0 && x < inner.x1 && y >= inner.y0 && y < inner.y1;
                        ASSERT_EQ(inside, layout.IsInterior(rect, x, y))
                            << w << "x" << h << " tile " << tile << " pixel " << x << "," << y;
                    }
                }
            }
        }
    }
}

TEST(FrameLayout, BorderPartialsCoverEveryBandPixelsSourcesOnceInOrder) {
    const Filter filter(FilterKind::kGaussian, 3, 0.5f);
    const FrameLayout layout(11, 9, 4, filter);
    std::map<std::tuple<int, int, int>, int> seen;
    for (int t = 0; t < layout.tileCount(); ++t) {
        const TileRect tile = layout.Tile(t);
        std::tuple<int, int, int> previous{-1, -1, -1};
        layout.ForEachBorderPartial(tile, [&](int px, int py, int k) {
            EXPECT_TRUE(layout.IsBand(px, py)) << px << "," << py;
            EXPECT_TRUE(Contains(tile, px + NeighbourDx(k), py + NeighbourDy(k)));
            const std::tuple<int, int, int> rowMajor{py, px, k};
            EXPECT_LT(previous, rowMajor);
            previous = rowMajor;
            ++seen[{px, py, k}];
        });
    }
    size_t expected = 0;
    for (int py = 0; py < layout.height(); ++py) {
        for (int px = 0; px < layout.width(); ++px) {
            if (!layout.IsBand(px, py)) continue;
            for (int k = 0; k < kNeighbourhood; ++k) {
                const int qx = px + NeighbourDx(k), qy = py + NeighbourDy(k);
                if (qx < 0 || qy < 0 || qx >= layout.width() || qy >= layout.height()) continue;
                ++expected;
                EXPECT_EQ((seen[{px, py, k}]), 1) << px << "," << py << " k " << k;
            }
        }
    }
    EXPECT_EQ(seen.size(), expected);
    EXPECT_GT(expected, 100u);
}

RenderSettings Cropped(int width, int height, int tileSize, CropWindow crop) {
    RenderSettings s;
    s.width = width;
    s.height = height;
    s.tileSize = tileSize;
    s.crop = crop;
    return s;
}

// A crop's tiles cover its window and the one-pixel ring its filter reaches, inside the frame.
TEST(FrameLayout, ACropsTilesCoverItsWindowAndTheRingAroundIt) {
    const Filter gaussian(FilterKind::kGaussian, 2, 0.5f);
    const FrameLayout layout(Cropped(20, 10, 4, {5, 0, 9, 3}), gaussian);
    EXPECT_EQ(layout.window(), (TileRect{5, 0, 9, 3}));
    EXPECT_EQ(layout.traced(), (TileRect{4, 0, 10, 4}));  // no ring above row 0
    EXPECT_EQ(layout.tilesX(), 2);
    EXPECT_EQ(layout.tilesY(), 1);
    EXPECT_EQ(layout.Tile(1), (TileRect{8, 0, 10, 4}));
    EXPECT_FALSE(layout.IsInterior(layout.Tile(0), 4, 1));  // the ring is never reconstructed
    const Filter box(FilterKind::kBox, 2, 0.5f);
    EXPECT_EQ(FrameLayout(Cropped(20, 10, 4, {5, 0, 9, 3}), box).traced(),
              (TileRect{5, 0, 9, 3}));  // the box filter reaches no neighbour
    const FrameLayout whole(Cropped(20, 10, 4, {0, 0, 20, 10}), gaussian);
    EXPECT_EQ(whole.traced(), (TileRect{0, 0, 20, 10}));
    EXPECT_EQ(whole.tileCount(), FrameLayout(20, 10, 4, gaussian).tileCount());
}

// Each partial sum a band pixel of the window needs comes from exactly one tile, in the
// canonical order, and the interiors and band pixels are exactly the window's pixels.
TEST(FrameLayout, ACropsBandPixelsGetEachPartialOnceAndItsInteriorsStayInTheWindow) {
    const Filter filter(FilterKind::kGaussian, 3, 0.5f);
    for (const CropWindow crop :
         {CropWindow{0, 0, 11, 9}, CropWindow{3, 2, 8, 7}, CropWindow{0, 0, 1, 1},
          CropWindow{10, 8, 11, 9}, CropWindow{4, 4, 5, 5}, CropWindow{1, 0, 10, 2}}) {
        for (const int tileSize : {1, 2, 4, 16}) {
            const FrameLayout layout(Cropped(11, 9, tileSize, crop), filter);
            const TileRect window = layout.window();
            std::map<std::tuple<int, int, int>, int> seen;
            std::map<std::pair<int, int>, int> interior;
            for (int t = 0; t < layout.tileCount(); ++t) {
                const TileRect tile = layout.Tile(t);
                const TileRect inner = layout.InteriorOf(tile);
                for (int y = inner.y0; y < inner.y1; ++y) {
                    for (int x = inner.x0; x < inner.x1; ++x) ++interior[{x, y}];
                }
                layout.ForEachBorderPartial(tile, [&](int px, int py, int k) {
                    EXPECT_TRUE(Contains(window, px, py));
                    EXPECT_TRUE(layout.IsBand(px, py));
                    EXPECT_TRUE(Contains(tile, px + NeighbourDx(k), py + NeighbourDy(k)));
                    ++seen[{px, py, k}];
                });
            }
            size_t expected = 0;
            for (int py = window.y0; py < window.y1; ++py) {
                for (int px = window.x0; px < window.x1; ++px) {
                    const bool band = layout.IsBand(px, py);
                    EXPECT_EQ(interior.count({px, py}), band ? 0u : 1u) << px << "," << py;
                    if (!band) continue;
                    for (int k = 0; k < kNeighbourhood; ++k) {
                        const int qx = px + NeighbourDx(k), qy = py + NeighbourDy(k);
                        if (qx < 0 || qy < 0 || qx >= 11 || qy >= 9) continue;
                        ++expected;
                        EXPECT_EQ((seen[{px, py, k}]), 1) << crop.ToText() << " tile " << tileSize
                                                          << " " << px << "," << py << " k " << k;
                    }
                }
            }
            EXPECT_EQ(seen.size(), expected);
            size_t interiors = 0;
            for (const auto& [pixel, count] : interior) interiors += size_t(count);
            EXPECT_EQ(interiors, interior.size());
        }
    }
}

}  // namespace
}  // namespace rayfarm::render
