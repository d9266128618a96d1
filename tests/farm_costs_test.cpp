// What a farm's overhead is made of (coordinator/worker_costs.h): each worker's time to join
// and each tile's time beyond tracing, measured by the coordinator from its workers' results.
// The worker here holds every tile 30 ms after rendering it (--test-tile-delay-ms), time that
// is no tracing: the per-tile cost must see at least that. Lower bounds only, since a sleep is
// never shorter than asked; no upper bound, which a busy machine could break.
#include <gtest/gtest.h>

#include "coordinator/farm.h"
#include "tests/farm_test_util.h"

namespace rayfarm::farmtest {
namespace {

TEST(FarmCostsTest, ATileHeldAfterRenderingIsCountedAsItsOverheadNotItsWork) {
    coordinator::FarmOptions options = TestOptions();
    options.localWorkers = 1;
    options.threadsPerWorker = 1;
    options.localWorkerArgs.push_back("--test-tile-delay-ms=30");
    const render::RenderSettings settings = SmallSettings(24);  // 4x3 tiles
    Expected<coordinator::FarmOutput> farm =
        coordinator::RenderOnFarm(TestBundle(), settings, options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    ASSERT_EQ(farm->workers.size(), 1u);
    const coordinator::WorkerStats& worker = farm->workers[0];
    ASSERT_EQ(worker.tiles, 12);
    EXPECT_GE(worker.joinSeconds, 0.0);
    EXPECT_GE(worker.overheadSecondsPerTile, 0.029);
    EXPECT_EQ(farm->joinSeconds, worker.joinSeconds);
    EXPECT_DOUBLE_EQ(farm->overheadSecondsPerTile, worker.overheadSecondsPerTile);
}

}  // namespace
}  // namespace rayfarm::farmtest
