// A peer that speaks the farm protocol and lies: forged pixels, counts and failures. Each lie
// is caught before it touches the image, the peer is blocked for the rest of the render, and
// the image is the single-process one. Endpoints are ipc:// in a private folder only.
#include <gtest/gtest.h>

#include "common/render/local_renderer.h"
#include "coordinator/farm.h"
#include "tests/farm_test_util.h"
#include "tests/security/forger.h"

namespace rayfarm::farmtest {
namespace {

using coordinator::FarmOptions;
using coordinator::FarmOutput;

class ForgedResultsTest : public ::testing::TestWithParam<Lie> {
protected:
    static void SetUpTestSuite() {
        world_ = new render::World(LoadWorld(ScenePath()));
        Expected<farm::SceneBundle> bundle =
            farm::BundleFromDisk(ScenePath(), scene::SceneFormat::kSdl);
        ASSERT_TRUE(bundle.ok()) << bundle.status().message();
        bundle_ = new farm::SceneBundle(std::move(*bundle));
        local_ = new image::Image(render::RenderLocal(*world_, SmallSettings(8), 2).image);
    }
    static void TearDownTestSuite() {
        delete world_;
        delete bundle_;
        delete local_;
    }

    static render::World* world_;
    static farm::SceneBundle* bundle_;
    static image::Image* local_;
    TempDir dir_;
};
render::World* ForgedResultsTest::world_ = nullptr;
farm::SceneBundle* ForgedResultsTest::bundle_ = nullptr;
image::Image* ForgedResultsTest::local_ = nullptr;

TEST_P(ForgedResultsTest, TheLieIsRejectedTheLiarBlockedAndTheImageUnchanged) {
    const std::string endpoint = dir_.Endpoint("farm.ipc");
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    options.waitForWorkers = 2;  // the forger surely gets jobs
    auto honest = StartWorker(endpoint);
    Forger forger(endpoint, GetParam());
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(*bundle_, SmallSettings(8), options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_TRUE(SameBytes(farm->image, *local_));
    EXPECT_GE(forger.jobs(), 1);
    const coordinator::WorkerStats* liar = FindWorker(*farm, kForgerPid);
    ASSERT_NE(liar, nullptr);
    EXPECT_EQ(liar->state, "banned");
    EXPECT_EQ(liar->tiles, 0);
    const bool forgedResult =
        GetParam() != Lie::kForgedBundleError && GetParam() != Lie::kForgedTileFailure;
    if (forgedResult) {
        EXPECT_EQ(farm->resultsRejected, 1) << "one bad result blocks the peer";
    }
    const coordinator::WorkerStats* good = FindWorker(*farm, honest->pid());
    ASSERT_NE(good, nullptr);
    EXPECT_EQ(good->tiles, farm->tiles);
}

INSTANTIATE_TEST_SUITE_P(EveryLie, ForgedResultsTest,
                         ::testing::Values(Lie::kNanPixel, Lie::kMissingPixel,
                                           Lie::kNegativePartial, Lie::kTooManyCameraRays,
                                           Lie::kForgedBundleError, Lie::kForgedTileFailure));

}  // namespace
}  // namespace rayfarm::farmtest
