// Exact verification (`rayfarm render --verify F`): tiles rendered a second time elsewhere and
// compared byte for byte. A peer whose tiles pass every check alone (white, or one ulp off the
// truth) is caught, blocked and its tiles rendered again; an honest farm gives the same bytes.
// Endpoints are ipc:// in a private folder only.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <thread>

#include "common/farm/bundle.h"
#include "common/render/assembler.h"
#include "common/render/filter.h"
#include "coordinator/farm.h"
#include "coordinator/farm_journal.h"
#include "tests/farm_test_util.h"
#include "tests/security/forger.h"

namespace rayfarm::farmtest {
namespace {

using coordinator::FarmOptions;
using coordinator::FarmOutput;

constexpr int kTileSize = 8;

class VerifyTest : public ::testing::Test {
protected:
    static int TileCount() {
        const render::RenderSettings s = SmallSettings(kTileSize);
        return ((s.width + kTileSize - 1) / kTileSize) * ((s.height + kTileSize - 1) / kTileSize);
    }

    TempDir dir_;
};

class PlausibleLieTest : public VerifyTest, public ::testing::WithParamInterface<Lie> {};

TEST_P(PlausibleLieTest, IsCaughtByASecondOpinionAndItsTilesAreRenderedAgain) {
    const std::string endpoint = dir_.Endpoint("farm.ipc");
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    options.waitForWorkers = 2;  // the forger surely gets jobs
    options.verifyFraction = 1;
    auto honest = StartWorker(endpoint);
    Forger forger(endpoint, GetParam(), &TestWorld());
    Expected<FarmOutput> farm =
        coordinator::RenderOnFarm(TestBundle(), SmallSettings(kTileSize), options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_TRUE(SameBytes(farm->image, LocalImage()));
    EXPECT_GE(forger.jobs(), 1);
    EXPECT_EQ(farm->resultsRejected, 0) << "the lie passes every check on its own";
    const coordinator::WorkerStats* liar = FindWorker(*farm, kForgerPid);
    ASSERT_NE(liar, nullptr);
    EXPECT_EQ(liar->state, "banned");
    EXPECT_EQ(farm->liars, (std::vector<std::string>{liar->id}));
    EXPECT_GE(farm->verifyMismatches, 1);
    EXPECT_GE(farm->tilesChecked, farm->tiles) << "every tile, in the end";
    const coordinator::WorkerStats* good = FindWorker(*farm, honest->pid());
    ASSERT_NE(good, nullptr);
    EXPECT_NE(good->state, "banned");
}

INSTANTIATE_TEST_SUITE_P(WrongButPlausible, PlausibleLieTest,
                         ::testing::Values(Lie::kWhiteTile, Lie::kOneUlpOff));

// Without --verify the same lie goes into the image: what the flag is for.
TEST_F(VerifyTest, WithoutVerificationAPlausibleLieGetsIn) {
    const std::string endpoint = dir_.Endpoint("farm.ipc");
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    options.waitForWorkers = 2;
    auto honest = StartWorker(endpoint);
    Forger forger(endpoint, Lie::kWhiteTile);
    Expected<FarmOutput> farm =
        coordinator::RenderOnFarm(TestBundle(), SmallSettings(kTileSize), options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_FALSE(SameBytes(farm->image, LocalImage()));
    EXPECT_EQ(farm->tilesChecked, 0);
    EXPECT_EQ(farm->ownRenders, 0);
}

TEST_F(VerifyTest, AnHonestFarmChecksTheFractionAndGivesTheSameBytes) {
    const std::string endpoint = dir_.Endpoint("farm.ipc");
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    options.waitForWorkers = 2;
    options.verifyFraction = 0.25;
    auto first = StartWorker(endpoint);
    auto second = StartWorker(endpoint);
    Expected<FarmOutput> farm =
        coordinator::RenderOnFarm(TestBundle(), SmallSettings(kTileSize), options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_TRUE(SameBytes(farm->image, LocalImage()));
    EXPECT_EQ(farm->tilesChecked, int(std::ceil(0.25 * TileCount())));
    EXPECT_EQ(farm->verifyMismatches, 0);
    EXPECT_TRUE(farm->liars.empty());
    EXPECT_EQ(farm->tilesDiscarded, 0);
    for (const coordinator::WorkerStats& w : farm->workers) EXPECT_NE(w.state, "banned");
}

TEST_F(VerifyTest, WithOneWorkerTheCoordinatorChecks) {
    FarmOptions options = TestOptions();
    options.localWorkers = 1;
    options.verifyFraction = 1;
    Expected<FarmOutput> farm =
        coordinator::RenderOnFarm(TestBundle(), SmallSettings(kTileSize), options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_TRUE(SameBytes(farm->image, LocalImage()));
    EXPECT_EQ(farm->tilesChecked, TileCount());
    EXPECT_EQ(farm->ownRenders, TileCount());
    EXPECT_EQ(farm->verifyMismatches, 0);
}

TEST_F(VerifyTest, ALoneLiarIsCaughtByTheCoordinatorAndTheRenderWaitsForAnHonestWorker) {
    const std::string endpoint = dir_.Endpoint("farm.ipc");
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    options.verifyFraction = 1;
    std::unique_ptr<ChildProcess> honest;
    Forger forger(endpoint, Lie::kOneUlpOff, &TestWorld());
    // The forger is alone at first: the coordinator checks it, catches it and blocks it; the
    // honest worker that comes later renders every tile.
    std::thread late([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(1500));
        honest = StartWorker(endpoint);
    });
    Expected<FarmOutput> farm =
        coordinator::RenderOnFarm(TestBundle(), SmallSettings(kTileSize), options);
    late.join();
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_TRUE(SameBytes(farm->image, LocalImage()));
    const coordinator::WorkerStats* liar = FindWorker(*farm, kForgerPid);
    ASSERT_NE(liar, nullptr);
    EXPECT_EQ(liar->state, "banned");
    EXPECT_GE(farm->ownRenders, 1);
}

// The journal of a render that caught a liar: its unverified tiles went in when accepted and
// were taken out by discard records, so a resume from it rebuilds the honest image exactly.
TEST_F(VerifyTest, TheJournalForgetsWhatTheLiarSent) {
    const std::string endpoint = dir_.Endpoint("farm.ipc");
    const render::RenderSettings settings = SmallSettings(kTileSize);
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    options.waitForWorkers = 2;
    options.verifyFraction = 0.5;
    options.journalPath = dir_.path() + "/out.rayfarm-journal";
    auto honest = StartWorker(endpoint);
    Forger forger(endpoint, Lie::kWhiteTile);
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(TestBundle(), settings, options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_TRUE(SameBytes(farm->image, LocalImage()));
    ASSERT_EQ(farm->liars.size(), 1u);

    Expected<coordinator::JournalContents> contents = coordinator::ReadJournal(options.journalPath);
    ASSERT_TRUE(contents.ok()) << contents.status().message();
    EXPECT_GT(contents->records.size(), size_t(farm->tiles)) << "tiles, discards, tiles again";
    const render::Filter filter(settings.filter, settings.samplesPerAxis, settings.filterSigma);
    const render::FrameLayout layout(settings.width, settings.height, settings.tileSize, filter);
    render::Assembler assembler(layout, filter);
    Expected<coordinator::ReplayedTiles> replayed =
        coordinator::ReplayJournal(options.journalPath, *contents, contents->header, assembler);
    ASSERT_TRUE(replayed.ok()) << replayed.status().message();
    ASSERT_TRUE(assembler.Complete());
    EXPECT_TRUE(SameBytes(assembler.Finish(), LocalImage()));
}

}  // namespace
}  // namespace rayfarm::farmtest
