// Stragglers: a worker that heartbeats but never finishes its tiles must not hold the render
// back. Backup copies (FarmOptions::speculate) and the tile deadline (tileTimeoutSeconds) each
// finish the render, with the single-process bytes, while the straggler stays alive.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <thread>

#include "common/util/stopwatch.h"
#include "coordinator/farm.h"
#include "tests/farm_test_util.h"

namespace rayfarm::farmtest {
namespace {

using coordinator::FarmOptions;
using coordinator::FarmOutput;
using coordinator::WorkerStats;
using farm::SceneBundle;

// An hour per tile: without mitigation the render would wait that long for its last tiles.
constexpr const char* kHang = "--test-tile-delay-ms=3600000";

class FarmStragglersTest : public ::testing::Test {
protected:
    // Waits (a little) for a line in a worker's log: the worker handles the coordinator's last
    // messages after the render has returned.
    static bool LogSays(const std::string& path, const std::string& text) {
        util::Stopwatch clock;
        while (clock.Seconds() < 3) {
            if (ReadFile(path).find(text) != std::string::npos) return true;
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        return false;
    }

    static int Count(const std::string& text, const std::string& word) {
        int count = 0;
        for (size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) {
            ++count;
        }
        return count;
    }

    TempDir dir_;
};

TEST_F(FarmStragglersTest, BackupCopiesFinishTheTilesOfAHungWorker) {
    const std::string endpoint = dir_.Endpoint("farm.ipc");
    const std::string log = dir_.path() + "/hung.log";
    auto hung = StartWorker(endpoint, {kHang}, "info", log);
    auto healthy = StartWorker(endpoint);
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    options.waitForWorkers = 2;  // the hung worker surely holds tiles
    options.speculateAfterSeconds = 0.5;
    util::Stopwatch clock;
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_LT(clock.Seconds(), 15.0);
    EXPECT_TRUE(SameBytes(farm->image, LocalImage()));
    const WorkerStats* straggler = FindWorker(*farm, hung->pid());
    ASSERT_NE(straggler, nullptr);
    EXPECT_EQ(straggler->tiles, 0);
    EXPECT_EQ(straggler->state, "finished");  // it heartbeat all along: never declared dead
    const WorkerStats* good = FindWorker(*farm, healthy->pid());
    ASSERT_NE(good, nullptr);
    EXPECT_EQ(good->tiles, farm->tiles);
    // One rendering, one queued (two credits): both backed up, both backups won.
    EXPECT_EQ(farm->backupCopies, options.creditsPerWorker);
    EXPECT_EQ(farm->backupWins, farm->backupCopies);
    EXPECT_EQ(farm->tilesRequeued, 0);
    EXPECT_EQ(farm->tileFailures, 0);
    // Both losing copies were called off (the queued one may already have started: the
    // thread freed by the first cancel picks it up at once).
    EXPECT_TRUE(LogSays(log, "over; waiting for the next one")) << ReadFile(log);
    EXPECT_EQ(Count(ReadFile(log), " cancelled "), options.creditsPerWorker) << ReadFile(log);
}

TEST_F(FarmStragglersTest, TileDeadlineRequeuesTilesOfALiveWorker) {
    const std::string endpoint = dir_.Endpoint("farm.ipc");
    auto hung = StartWorker(endpoint, {kHang});
    auto healthy = StartWorker(endpoint);
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    options.waitForWorkers = 2;
    options.speculate = false;  // the deadline alone
    // One tile out per worker, so the deadline measures one tile's render and not the queue
    // behind it, and a margin for a busy machine: only the hung worker may miss it.
    options.creditsPerWorker = 1;
    options.tileTimeoutSeconds = 2.0;
    util::Stopwatch clock;
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_LT(clock.Seconds(), 15.0);
    EXPECT_GE(clock.Seconds(), options.tileTimeoutSeconds);
    EXPECT_TRUE(SameBytes(farm->image, LocalImage()));
    EXPECT_EQ(farm->backupCopies, 0);
    EXPECT_GE(farm->tilesTimedOut, 1);
    EXPECT_EQ(farm->tileFailures, farm->tilesTimedOut);  // a timeout counts as a failure
    EXPECT_GE(farm->tilesRequeued, farm->tilesTimedOut);
    const WorkerStats* straggler = FindWorker(*farm, hung->pid());
    ASSERT_NE(straggler, nullptr);
    EXPECT_EQ(straggler->tiles, 0);
    EXPECT_NE(straggler->state, "dead");
}

// A tile that outlives its deadline on every try fails the render, naming the deadline,
// instead of hanging it.
TEST_F(FarmStragglersTest, TileThatNeverFinishesFailsTheRenderAtItsDeadline) {
    const std::string endpoint = dir_.Endpoint("farm.ipc");
    auto hung = StartWorker(endpoint, {kHang});
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    options.tileTimeoutSeconds = 0.3;
    options.maxTileAttempts = 2;
    options.creditsPerWorker = 1;  // one tile at a time: it fails twice before the ban
    util::Stopwatch clock;
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_FALSE(farm.ok());
    EXPECT_LT(clock.Seconds(), 10.0);
    EXPECT_NE(farm.status().message().find("0.3 s tile deadline"), std::string::npos)
        << farm.status().message();
}

// Healthy workers are left alone: no tile of a quick render is old enough for a backup.
TEST_F(FarmStragglersTest, NoBackupsOnAHealthyFarm) {
    FarmOptions options = TestOptions();
    options.localWorkers = 2;
    options.waitForWorkers = 2;
    // The median rule is what is tested here; the 2 s floor is raised because on a machine
    // loaded far beyond its cores a queued tile of a healthy worker can pass 2 s of age.
    options.speculateAfterSeconds = 10;
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_TRUE(SameBytes(farm->image, LocalImage()));
    EXPECT_EQ(farm->backupCopies, 0);
    EXPECT_EQ(farm->tilesTimedOut, 0);
}

}  // namespace
}  // namespace rayfarm::farmtest
