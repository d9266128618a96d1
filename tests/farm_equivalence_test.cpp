// The farm's reason to exist: an image assembled from tiles traced by worker processes is
// bit-identical to the single-process image, for any tile size and worker count.
#include <gtest/gtest.h>

#include <tuple>

#include "common/render/local_renderer.h"
#include "coordinator/farm.h"
#include "tests/farm_test_util.h"

namespace rayfarm::farmtest {
namespace {

class FarmEquivalenceTest : public ::testing::Test {};

TEST_F(FarmEquivalenceTest, BundleHoldsSceneAndTexture) {
    ASSERT_EQ(TestBundle().files.size(), 2u);
    EXPECT_EQ(TestBundle().files.count(TestBundle().mainFile), 1u);
    bool texture = false;
    for (const auto& [name, bytes] : TestBundle().files) {
        texture = texture || name.ends_with("checker.png");
    }
    EXPECT_TRUE(texture);
}

TEST_F(FarmEquivalenceTest, SameBytesForEveryTileSizeAndWorkerCount) {
    for (int tileSize : {8, 16, 32, 61}) {
        const render::RenderSettings settings = SmallSettings(tileSize);
        const render::RenderOutput local = render::RenderLocal(TestWorld(), settings, 2);
        for (int workers : {1, 2, 3}) {
            SCOPED_TRACE("tile " + std::to_string(tileSize) + ", " + std::to_string(workers) +
                         " workers");
            coordinator::FarmOptions options = TestOptions();
            options.localWorkers = workers;
            options.threadsPerWorker = 1;
            options.waitForWorkers = workers;  // a tiny render, shared all the same
            // Every worker keeps the tiles it was dealt: on a busy machine a backup copy could
            // otherwise win all of a slow worker's tiles (backups are tested on their own).
            options.speculate = false;
            Expected<coordinator::FarmOutput> farm =
                coordinator::RenderOnFarm(TestBundle(), settings, options);
            ASSERT_TRUE(farm.ok()) << farm.status().message();
            EXPECT_TRUE(SameBytes(farm->image, local.image));
            EXPECT_EQ(farm->rays.total(), local.rays.total());
            EXPECT_EQ(farm->tiles, local.tiles);
            EXPECT_EQ(int(farm->workers.size()), workers);
            int tiles = 0;
            for (const coordinator::WorkerStats& w : farm->workers) {
                tiles += w.tiles;
                EXPECT_TRUE(w.local);
                EXPECT_GT(w.tiles, 0) << w.id;
            }
            EXPECT_EQ(tiles, farm->tiles);
        }
    }
}

// Worker threads share one World and keep one TileRenderer each: still the same bytes, also
// at 4x4 samples with the box filter (no band pixels at all).
TEST_F(FarmEquivalenceTest, SameBytesWithThreadsPerWorkerAndOtherFilter) {
    for (render::FilterKind filter : {render::FilterKind::kGaussian, render::FilterKind::kBox}) {
        render::RenderSettings settings = SmallSettings(16);
        settings.samplesPerAxis = 4;
        settings.filter = filter;
        const render::RenderOutput local = render::RenderLocal(TestWorld(), settings, 1);
        coordinator::FarmOptions options = TestOptions();
        options.localWorkers = 2;
        options.threadsPerWorker = 3;
        Expected<coordinator::FarmOutput> farm =
            coordinator::RenderOnFarm(TestBundle(), settings, options);
        ASSERT_TRUE(farm.ok()) << farm.status().message();
        EXPECT_TRUE(SameBytes(farm->image, local.image));
    }
}

// Issue 3's budget: at most 48 bytes on the wire per pixel at 4x4 samples and 32-pixel
// tiles (float RGB interior pixels plus the band pixels' partial sums come to about 34).
TEST_F(FarmEquivalenceTest, BytesPerPixelWithinBudget) {
    render::RenderSettings settings = SmallSettings(32);
    settings.width = 256;
    settings.height = 192;
    settings.samplesPerAxis = 4;
    settings.maxDepth = 3;
    coordinator::FarmOptions options = TestOptions();
    options.localWorkers = 2;
    Expected<coordinator::FarmOutput> farm =
        coordinator::RenderOnFarm(TestBundle(), settings, options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    std::printf(
        "bytes per pixel at 4x4 samples, 32-px tiles, 256x192: %.2f (received %llu, "
        "sent %llu)\n",
        farm->bytesPerPixel, static_cast<unsigned long long>(farm->bytesReceived),
        static_cast<unsigned long long>(farm->bytesSent));
    EXPECT_LE(farm->bytesPerPixel, 48.0);
    EXPECT_GT(farm->bytesPerPixel, 12.0);  // at least the float RGB of every pixel
    EXPECT_EQ(farm->bundlesSent, 2);
}

}  // namespace
}  // namespace rayfarm::farmtest
