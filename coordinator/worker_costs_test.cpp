#include "coordinator/worker_costs.h"

#include <gtest/gtest.h>

namespace rayfarm::coordinator {
namespace {

TEST(WorkerCosts, NothingIsKnownBeforeTheResultsThatTellIt) {
    WorkerCosts costs;
    EXPECT_EQ(costs.JoinSeconds(), -1);
    EXPECT_EQ(costs.OverheadSecondsPerTile(1), -1);
    costs.NoteResult(2.5, 0.5);
    EXPECT_DOUBLE_EQ(costs.JoinSeconds(), 2.0);
    EXPECT_EQ(costs.OverheadSecondsPerTile(1), -1);
}

TEST(WorkerCosts, OneThreadSplitsItsTimeExactly) {
    // Joins, spends 1 s on the bundle and world, then tiles of 0.2 s with 0.05 s between.
    WorkerCosts costs;
    double now = 1.0;
    for (int tile = 0; tile < 5; ++tile) {
        now += 0.2;
        costs.NoteResult(now, 0.2);
        now += 0.05;
    }
    EXPECT_DOUBLE_EQ(costs.JoinSeconds(), 1.0);
    EXPECT_NEAR(costs.OverheadSecondsPerTile(1), 0.05, 1e-12);
}

TEST(WorkerCosts, ThreadsRenderingAtOnceAreCapacityNotOverhead) {
    // Two threads, each a tile of 1 s at a time, results in pairs, no gap between.
    WorkerCosts costs;
    for (int pair = 1; pair <= 3; ++pair) {
        costs.NoteResult(double(pair), 1.0);
        costs.NoteResult(double(pair), 1.0);
    }
    EXPECT_DOUBLE_EQ(costs.JoinSeconds(), 0.0);
    EXPECT_EQ(costs.OverheadSecondsPerTile(2), 0.0);  // the first's twin ran alongside it
}

TEST(WorkerCosts, WithSeveralThreadsTheEstimateIsLowNeverHigh) {
    // Two threads, tiles of 1 s, then 0.5 s idle each: pairs every 1.5 s.
    WorkerCosts costs;
    for (int pair = 1; pair <= 3; ++pair) {
        costs.NoteResult(1.5 * pair, 1.0);
        costs.NoteResult(1.5 * pair, 1.0);
    }
    EXPECT_DOUBLE_EQ(costs.JoinSeconds(), 0.5);
    EXPECT_GT(costs.OverheadSecondsPerTile(2), 0.0);
    EXPECT_LE(costs.OverheadSecondsPerTile(2), 0.5);
}

}  // namespace
}  // namespace rayfarm::coordinator
