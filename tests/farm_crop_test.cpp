// A crop renders only its window, and every pixel of it holds the bytes it holds in the whole
// frame's image: in this process for any threads and tiles, and on the farm. The window's
// edge pixels need the samples of the pixels around it; those are traced again, with the
// same random numbers, since each is a function of the pixel and the sample.
#include <gtest/gtest.h>

#include <vector>

#include "common/render/local_renderer.h"
#include "coordinator/farm.h"
#include "tests/farm_test_util.h"

namespace rayfarm::farmtest {
namespace {

image::Image Cut(const image::Image& whole, const render::CropWindow& crop) {
    image::Image part;
    part.width = crop.width();
    part.height = crop.height();
    part.pixels.reserve(size_t(part.width) * part.height);
    for (int y = crop.y0; y < crop.y1; ++y) {
        for (int x = crop.x0; x < crop.x1; ++x) part.pixels.push_back(whole.at(x, y));
    }
    return part;
}

// 96 x 72 frames (SmallSettings): corners, single pixels on an edge and inside, windows across
// tile edges (at 8, 16 and 32), thin strips, and the whole frame.
const std::vector<render::CropWindow>& Crops() {
    static const std::vector<render::CropWindow> crops{
        {0, 0, 96, 72},  {0, 0, 5, 4},     {91, 67, 96, 72}, {95, 0, 96, 9},  {40, 30, 41, 31},
        {0, 71, 1, 72},  {7, 7, 9, 17},    {6, 14, 35, 19},  {31, 0, 33, 72}, {1, 1, 95, 71},
        {0, 40, 96, 41}, {15, 15, 16, 16}, {63, 31, 66, 34}};
    return crops;
}

TEST(FarmCropTest, ACropIsTheRegionOfTheWholeImageForAnyTilesAndThreads) {
    for (const render::FilterKind filter :
         {render::FilterKind::kGaussian, render::FilterKind::kBox}) {
        for (const int n : {2, 4}) {
            render::RenderSettings settings = SmallSettings(8);
            settings.filter = filter;
            settings.samplesPerAxis = n;
            const render::RenderOutput whole = render::RenderLocal(TestWorld(), settings, 2);
            for (const render::CropWindow& crop : Crops()) {
                for (const int tileSize : {1, 3, 8, 32}) {
                    // Tile 1 traces a tile per pixel: only the small windows, to stay quick.
                    if (tileSize == 1 && crop.width() * crop.height() > 64) continue;
                    for (const int threads : {1, 2}) {
                        SCOPED_TRACE("crop " + crop.ToText() + " tile " + std::to_string(tileSize) +
                                     " threads " + std::to_string(threads) + " spp " +
                                     std::to_string(n) +
                                     (filter == render::FilterKind::kBox ? " box" : " gaussian"));
                        render::RenderSettings cropped = settings;
                        cropped.tileSize = tileSize;
                        cropped.crop = crop;
                        const render::RenderOutput part =
                            render::RenderLocal(TestWorld(), cropped, threads);
                        EXPECT_TRUE(SameBytes(part.image, Cut(whole.image, crop)));
                        // The window's pixels are traced, and the ring around it only where
                        // the filter reaches out.
                        EXPECT_GE(part.rays.camera, uint64_t(crop.width()) * crop.height() * n * n);
                        if (filter == render::FilterKind::kBox) {
                            EXPECT_EQ(part.rays.camera,
                                      uint64_t(crop.width()) * crop.height() * n * n);
                        }
                    }
                }
            }
        }
    }
}

TEST(FarmCropTest, AFarmRendersTheSameBytesOfACrop) {
    const render::CropWindow crop{6, 14, 35, 19};
    render::RenderSettings settings = SmallSettings(8);
    settings.crop = crop;
    coordinator::FarmOptions options = TestOptions();
    options.localWorkers = 2;
    options.threadsPerWorker = 1;
    Expected<coordinator::FarmOutput> farm =
        coordinator::RenderOnFarm(TestBundle(), settings, options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_TRUE(SameBytes(farm->image, Cut(LocalImage(), crop)));
    EXPECT_EQ(farm->image.width, crop.width());
    EXPECT_EQ(farm->rays.total(), render::RenderLocal(TestWorld(), settings, 2).rays.total());
}

}  // namespace
}  // namespace rayfarm::farmtest
