// A peer that speaks the farm protocol and lies: forged pixels, counts and failures. Each lie
// is caught before it touches the image, the peer is blocked for the rest of the render, and
// the image is the single-process one. Endpoints are ipc:// in a private folder only.
#include <gtest/gtest.h>

#include "coordinator/farm.h"
#include "tests/farm_test_util.h"
#include "tests/security/forger.h"

namespace rayfarm::farmtest {
namespace {

using coordinator::FarmOptions;
using coordinator::FarmOutput;

class ForgedResultsTest : public ::testing::TestWithParam<Lie> {
protected:
    TempDir dir_;
};

TEST_P(ForgedResultsTest, TheLieIsRejectedTheLiarBlockedAndTheImageUnchanged) {
    const std::string endpoint = dir_.Endpoint("farm.ipc");
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    options.waitForWorkers = 2;  // the forger surely gets jobs
    auto honest = StartWorker(endpoint);
    Forger forger(endpoint, GetParam());
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_TRUE(SameBytes(farm->image, LocalImage()));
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
