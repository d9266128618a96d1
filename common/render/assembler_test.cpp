#include "common/render/assembler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "common/render/reconstruction.h"
#include "common/render/tile_order.h"

namespace rayfarm::render {
namespace {

// A made-up sample for every sub-pixel cell of the frame: distinct, so that a partial put in
// the wrong place shows.
Color SampleAt(int sx, int sy) {
    return Color(0.25f * float(sx) + 0.5f, 0.125f * float(sy), 0.01f * float((sx * 7) ^ sy));
}

// What a tile ships for these samples: its interior pixels reconstructed whole, and its
// partial sums for band pixels, as TileRenderer makes them.
TileResult ResultOf(const FrameLayout& layout, const Filter& filter, int tileIndex) {
    TileResult result;
    result.tileIndex = tileIndex;
    result.rect = layout.Tile(tileIndex);
    const TileRect& r = result.rect;
    for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) {
            if (!layout.IsInterior(r, x, y)) continue;
            result.interiorPixels.push_back(
                ReconstructPixel(filter, x, y, layout.width(), layout.height(), SampleAt));
        }
    }
    layout.ForEachBorderPartial(r, [&](int px, int py, int k) {
        result.borderPartials.push_back(
            PartialSum(filter, px, py, px + NeighbourDx(k), py + NeighbourDy(k), SampleAt));
    });
    result.rays.camera = uint64_t(r.pixels());
    return result;
}

class AssemblerTest : public ::testing::Test {
protected:
    const Filter filter_{FilterKind::kGaussian, 4, 0.5f};
};

// The orders tiles may arrive in: spread (as dealt), reversed and rotated, and row by row.
std::vector<std::vector<int>> Orders(const FrameLayout& layout) {
    std::vector<int> rows(size_t(layout.tileCount()));
    for (int i = 0; i < layout.tileCount(); ++i) rows[size_t(i)] = i;
    std::vector<int> mixed = rows;
    std::reverse(mixed.begin(), mixed.end());
    std::rotate(mixed.begin(), mixed.begin() + mixed.size() / 2, mixed.end());
    return {SpreadTileOrder(layout.tilesX(), layout.tilesY()), mixed, rows};
}

// Tiles in any order give every pixel of the window, band pixels included, the very bits of
// the pixel reconstructed from the whole frame's samples at once: for tiles of one and two
// pixels (all edge, no middle), tiles that do not divide the frame, crops, and whether or not
// the assembler keeps its partials for Remove.
TEST_F(AssemblerTest, AnyOrderGivesThePixelsOfTheWholeFrame) {
    const int width = 13, height = 10;
    const std::vector<std::optional<CropWindow>> crops = {
        std::nullopt, CropWindow{2, 3, 11, 9}, CropWindow{0, 4, 13, 5}, CropWindow{6, 0, 7, 10}};
    for (const std::optional<CropWindow>& crop : crops) {
        for (const int tileSize : {1, 2, 3, 5, 16}) {
            RenderSettings settings;
            settings.width = width;
            settings.height = height;
            settings.tileSize = tileSize;
            settings.crop = crop;
            const FrameLayout layout(settings, filter_);
            const TileRect& window = layout.window();
            for (const std::vector<int>& order : Orders(layout)) {
                for (const auto removal :
                     {Assembler::Removal::kNever, Assembler::Removal::kAllowed}) {
                    Assembler assembler(layout, filter_, removal);
                    uint64_t cameraRays = 0;
                    for (const int tile : order) {
                        EXPECT_FALSE(assembler.Complete());
                        const TileResult result = ResultOf(layout, filter_, tile);
                        cameraRays += result.rays.camera;
                        bool accepted = false;
                        ASSERT_TRUE(assembler.Add(result, &accepted).ok());
                        EXPECT_TRUE(accepted);
                        EXPECT_TRUE(assembler.HasTile(tile));
                    }
                    ASSERT_TRUE(assembler.Complete());
                    EXPECT_EQ(assembler.tilesDone(), layout.tileCount());
                    EXPECT_EQ(assembler.rays().camera, cameraRays);
                    const image::Image image = assembler.Finish();
                    ASSERT_EQ(image.width, window.width());
                    ASSERT_EQ(image.height, window.height());
                    for (int y = window.y0; y < window.y1; ++y) {
                        for (int x = window.x0; x < window.x1; ++x) {
                            const Color whole =
                                ReconstructPixel(filter_, x, y, width, height, SampleAt);
                            ASSERT_EQ(image.at(x - window.x0, y - window.y0), whole)
                                << "tile size " << tileSize << " pixel " << x << "," << y
                                << (crop ? " crop " + crop->ToText() : "");
                        }
                    }
                }
            }
        }
    }
}

TEST_F(AssemblerTest, ADuplicateTileIsIgnored) {
    const FrameLayout layout(8, 8, 4, filter_);
    Assembler assembler(layout, filter_);
    const TileResult result = ResultOf(layout, filter_, 1);
    bool accepted = false;
    ASSERT_TRUE(assembler.Add(result, &accepted).ok());
    EXPECT_TRUE(accepted);
    TileResult again = result;
    for (Color& c : again.interiorPixels) c = Color(99.0f);
    ASSERT_TRUE(assembler.Add(again, &accepted).ok());
    EXPECT_FALSE(accepted);
    EXPECT_EQ(assembler.tilesDone(), 1);
    EXPECT_EQ(assembler.rays().camera, result.rays.camera);
    const image::Image preview = assembler.Preview(Color(-1.0f));
    EXPECT_EQ(preview.at(5, 0), result.interiorPixels[0]);  // tile 1's first interior pixel
}

// A tile taken back out (its worker lied) and sent again honestly leaves no trace of the lie:
// not in the interior pixels, the band pixels' partials nor the ray counts.
TEST_F(AssemblerTest, ARemovedTileLeavesNoTraceOnceSentAgain) {
    const FrameLayout layout(13, 10, 4, filter_);
    Assembler honest(layout, filter_);
    Assembler lied(layout, filter_, Assembler::Removal::kAllowed);
    for (int tile = 0; tile < layout.tileCount(); ++tile) {
        ASSERT_TRUE(honest.Add(ResultOf(layout, filter_, tile)).ok());
        TileResult lie = ResultOf(layout, filter_, tile);
        if (tile == 5) {
            for (Color& c : lie.interiorPixels) c = Color(7.0f);
            for (Color& c : lie.borderPartials) c = Color(3.0f);
            lie.rays.camera += 1000;
        }
        ASSERT_TRUE(lied.Add(lie).ok());
    }
    ASSERT_TRUE(lied.Complete());
    lied.Remove(5);
    EXPECT_FALSE(lied.HasTile(5));
    EXPECT_FALSE(lied.Complete());
    EXPECT_EQ(lied.tilesDone(), layout.tileCount() - 1);
    EXPECT_EQ(lied.Preview(Color(-1.0f)).at(layout.Tile(5).x0, layout.Tile(5).y0), Color(-1.0f));
    bool accepted = false;
    ASSERT_TRUE(lied.Add(ResultOf(layout, filter_, 5), &accepted).ok());
    EXPECT_TRUE(accepted);
    ASSERT_TRUE(lied.Complete());
    EXPECT_EQ(lied.rays().camera, honest.rays().camera);
    const image::Image a = honest.Finish(), b = lied.Finish();
    for (int y = 0; y < layout.height(); ++y) {
        for (int x = 0; x < layout.width(); ++x) ASSERT_EQ(a.at(x, y), b.at(x, y)) << x << "," << y;
    }
}

TEST_F(AssemblerTest, MalformedResultsAreRefusedWithAReason) {
    const FrameLayout layout(8, 8, 4, filter_);
    Assembler assembler(layout, filter_);
    TileResult outOfRange = ResultOf(layout, filter_, 0);
    outOfRange.tileIndex = 4;
    const Status range = assembler.Add(outOfRange);
    ASSERT_FALSE(range.ok());
    EXPECT_NE(range.message().find("out of range"), std::string::npos) << range.message();

    TileResult wrongRect = ResultOf(layout, filter_, 0);
    wrongRect.rect = layout.Tile(1);
    const Status rect = assembler.Add(wrongRect);
    ASSERT_FALSE(rect.ok());
    EXPECT_NE(rect.message().find("wrong rectangle"), std::string::npos) << rect.message();

    TileResult shortPartials = ResultOf(layout, filter_, 0);
    shortPartials.borderPartials.pop_back();
    const Status count = assembler.Add(shortPartials);
    ASSERT_FALSE(count.ok());
    EXPECT_NE(count.message().find("partials; expected"), std::string::npos) << count.message();

    TileResult extraPixel = ResultOf(layout, filter_, 0);
    extraPixel.interiorPixels.push_back(Color(0.0f));
    EXPECT_FALSE(assembler.Add(extraPixel).ok());
    EXPECT_EQ(assembler.tilesDone(), 0);  // nothing malformed was taken in
    EXPECT_FALSE(assembler.HasTile(0));
}

// A preview shows what has arrived and `pending` elsewhere; band pixels of arrived tiles
// come from the partials at hand, the final value once all their tiles are in.
TEST_F(AssemblerTest, PreviewShowsArrivedTilesAndPendingElsewhere) {
    const FrameLayout layout(8, 8, 4, filter_);
    Assembler assembler(layout, filter_);
    const Color pending(0.0f, 1.0f, 0.0f);
    for (const int tile : {0, 1, 2})
        ASSERT_TRUE(assembler.Add(ResultOf(layout, filter_, tile)).ok());
    const image::Image preview = assembler.Preview(pending);
    const auto whole = [&](int x, int y) {
        return ReconstructPixel(filter_, x, y, 8, 8, SampleAt);
    };
    EXPECT_EQ(preview.at(5, 5), pending);  // tile 3 is not in
    EXPECT_EQ(preview.at(7, 7), pending);
    EXPECT_EQ(preview.at(1, 1), whole(1, 1));  // interior
    EXPECT_EQ(preview.at(3, 0), whole(3, 0));  // band, both its tiles in
    EXPECT_NE(preview.at(3, 3), whole(3, 3));  // band, tile 3's partial missing
    EXPECT_FALSE(assembler.Complete());
}

// What a preview shows at every pixel of the window while only the tiles `in` have arrived:
// `pending` in the others; a band pixel, the partials its arrived neighbour pixels give, in
// k order, over the whole weight.
Color PreviewPixel(const FrameLayout& layout, const Filter& filter, const std::vector<bool>& in,
                   Color pending, int x, int y) {
    const int w = layout.width(), h = layout.height();
    const int tile = layout.TileIndexOf(x, y);
    if (!in[size_t(tile)]) return pending;
    if (layout.IsInterior(layout.Tile(tile), x, y)) {
        return ReconstructPixel(filter, x, y, w, h, SampleAt);
    }
    Color sum(0.0f);
    for (int k = 0; k < kNeighbourhood; ++k) {
        const int qx = x + NeighbourDx(k), qy = y + NeighbourDy(k);
        if (qx < 0 || qy < 0 || qx >= w || qy >= h || !in[size_t(layout.TileIndexOf(qx, qy))]) {
            continue;
        }
        sum += PartialSum(filter, x, y, qx, qy, SampleAt);
    }
    return sum / WeightSum(filter, x, y, w, h);
}

// At every step of a render, and after a tile is taken out, the preview shows exactly that,
// whichever band pixels are finished already and whether or not the partials are kept.
TEST_F(AssemblerTest, EveryPreviewShowsWhatHasArrived) {
    const Color pending(-1.0f);
    for (const std::optional<CropWindow> crop :
         {std::optional<CropWindow>(), std::optional<CropWindow>(CropWindow{1, 2, 12, 9})}) {
        for (const int tileSize : {2, 3, 4}) {
            RenderSettings settings;
            settings.width = 13;
            settings.height = 10;
            settings.tileSize = tileSize;
            settings.crop = crop;
            const FrameLayout layout(settings, filter_);
            const TileRect& window = layout.window();
            for (const auto removal : {Assembler::Removal::kNever, Assembler::Removal::kAllowed}) {
                Assembler assembler(layout, filter_, removal);
                std::vector<bool> in(size_t(layout.tileCount()), false);
                const auto expectPreview = [&](const std::string& when) {
                    const image::Image preview = assembler.Preview(pending);
                    for (int y = window.y0; y < window.y1; ++y) {
                        for (int x = window.x0; x < window.x1; ++x) {
                            ASSERT_EQ(preview.at(x - window.x0, y - window.y0),
                                      PreviewPixel(layout, filter_, in, pending, x, y))
                                << when << ", tile size " << tileSize << ", pixel " << x << ","
                                << y;
                        }
                    }
                };
                for (const int tile : SpreadTileOrder(layout.tilesX(), layout.tilesY())) {
                    ASSERT_TRUE(assembler.Add(ResultOf(layout, filter_, tile)).ok());
                    in[size_t(tile)] = true;
                    expectPreview("after tile " + std::to_string(tile));
                }
                if (removal == Assembler::Removal::kNever) continue;
                const int middle =
                    layout.TileIndexOf((window.x0 + window.x1) / 2, (window.y0 + window.y1) / 2);
                assembler.Remove(middle);
                in[size_t(middle)] = false;
                expectPreview("without tile " + std::to_string(middle));
            }
        }
    }
}

}  // namespace
}  // namespace rayfarm::render
