// Adaptive sampling decides per pixel from the pixel's own samples, so an adaptive image is
// the same bytes whoever traces it: any threads, tiles, crops and farm workers. These tests
// hold it to that, and check that the decision is really taken per pixel (some pixels stop
// at the minimum, some go on).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/render/local_renderer.h"
#include "coordinator/farm.h"
#include "tests/farm_test_util.h"

namespace rayfarm::farmtest {
namespace {

// SmallSettings with adaptive sampling loose enough that flat pixels stop at two passes and
// strict enough that penumbrae, gloss and edges take more.
render::RenderSettings AdaptiveSettings(int tileSize) {
    render::RenderSettings s = SmallSettings(tileSize);
    s.adaptive = render::AdaptiveSampling{0.01f, 8, 64};
    return s;
}

image::Image Cut(const image::Image& whole, const render::CropWindow& crop) {
    image::Image part;
    part.width = crop.width();
    part.height = crop.height();
    for (int y = crop.y0; y < crop.y1; ++y) {
        for (int x = crop.x0; x < crop.x1; ++x) part.pixels.push_back(whole.at(x, y));
    }
    return part;
}

const render::RenderOutput& AdaptiveLocal() {
    static const auto* out = new render::RenderOutput(render::RenderLocal(
        TestWorld(), AdaptiveSettings(8), 2));  // never destroyed, as the util's images
    return *out;
}

TEST(FarmAdaptiveTest, TheDecisionIsTakenPerPixelBetweenTheLimits) {
    const render::RenderOutput& out = AdaptiveLocal();
    const render::RenderSettings s = AdaptiveSettings(8);
    const uint64_t pixels = uint64_t(s.width) * s.height;
    const uint64_t grid = uint64_t(s.samplesPerAxis) * s.samplesPerAxis;
    // 8 samples are two 2x2 grids; 64 are sixteen.
    EXPECT_GT(out.rays.camera, pixels * 2 * grid);
    EXPECT_LT(out.rays.camera, pixels * 16 * grid);
    // The first grid of every pixel is the uniform render's: adaptive only adds.
    render::RenderSettings uniform = SmallSettings(8);
    EXPECT_FALSE(SameBytes(out.image, LocalImage()));
    EXPECT_TRUE(SameBytes(render::RenderLocal(TestWorld(), uniform, 2).image, LocalImage()));
}

TEST(FarmAdaptiveTest, AnAdaptiveImageIsTheSameBytesForAnyThreadsAndTiles) {
    for (const int tileSize : {3, 8, 17, 96}) {
        for (const int threads : {1, 2, 4}) {
            SCOPED_TRACE("tile " + std::to_string(tileSize) + " threads " +
                         std::to_string(threads));
            const render::RenderOutput out =
                render::RenderLocal(TestWorld(), AdaptiveSettings(tileSize), threads);
            EXPECT_TRUE(SameBytes(out.image, AdaptiveLocal().image));
            EXPECT_EQ(out.rays.total(), AdaptiveLocal().rays.total());
        }
    }
}

// With the box filter a crop traces exactly its own pixels, so the camera rays of one-pixel
// crops add up to the window's only if each pixel takes the same passes alone as among its
// neighbours, in a tile of any size.
TEST(FarmAdaptiveTest, EachPixelTakesTheSamePassesAloneAsInItsTile) {
    render::RenderSettings settings = AdaptiveSettings(8);
    settings.filter = render::FilterKind::kBox;
    const render::CropWindow window{40, 20, 52, 28};  // across the tile edges at 48 and 24
    settings.crop = window;
    const render::RenderOutput whole = render::RenderLocal(TestWorld(), settings, 2);
    uint64_t cameraRays = 0;
    for (int y = window.y0; y < window.y1; ++y) {
        for (int x = window.x0; x < window.x1; ++x) {
            render::RenderSettings one = settings;
            one.crop = render::CropWindow{x, y, x + 1, y + 1};
            one.tileSize = 1;
            const render::RenderOutput pixel = render::RenderLocal(TestWorld(), one, 1);
            cameraRays += pixel.rays.camera;
            EXPECT_TRUE(
                SameBytes(pixel.image, Cut(whole.image, {x - window.x0, y - window.y0,
                                                         x - window.x0 + 1, y - window.y0 + 1})))
                << x << "," << y;
        }
    }
    EXPECT_EQ(cameraRays, whole.rays.camera);
}

TEST(FarmAdaptiveTest, ACropOfAnAdaptiveImageIsItsRegion) {
    for (const render::CropWindow& crop :
         {render::CropWindow{6, 14, 35, 19}, render::CropWindow{0, 0, 5, 4},
          render::CropWindow{63, 31, 66, 34}, render::CropWindow{95, 0, 96, 9}}) {
        render::RenderSettings cropped = AdaptiveSettings(5);
        cropped.crop = crop;
        EXPECT_TRUE(SameBytes(render::RenderLocal(TestWorld(), cropped, 2).image,
                              Cut(AdaptiveLocal().image, crop)))
            << crop.ToText();
    }
}

TEST(FarmAdaptiveTest, AFarmRendersTheSameBytesAsOneProcess) {
    for (const int workers : {1, 3}) {
        for (const int tileSize : {8, 13}) {
            SCOPED_TRACE("workers " + std::to_string(workers) + " tile " +
                         std::to_string(tileSize));
            coordinator::FarmOptions options = TestOptions();
            options.localWorkers = workers;
            options.threadsPerWorker = workers == 1 ? 2 : 1;
            Expected<coordinator::FarmOutput> farm =
                coordinator::RenderOnFarm(TestBundle(), AdaptiveSettings(tileSize), options);
            ASSERT_TRUE(farm.ok()) << farm.status().message();
            EXPECT_TRUE(SameBytes(farm->image, AdaptiveLocal().image));
            EXPECT_EQ(farm->rays.total(), AdaptiveLocal().rays.total());
        }
    }
}

}  // namespace
}  // namespace rayfarm::farmtest
