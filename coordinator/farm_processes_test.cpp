#include "coordinator/farm_processes.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "common/util/stopwatch.h"

namespace rayfarm::coordinator {
namespace {

// A local worker whose hello came after the render ended was never released, so it would
// wait for work that never comes: Stop does not give it the grace the released ones get.
TEST(LocalWorkers, StopEndsAWorkerThatNeverJoinedAtOnce) {
    LocalWorkers workers;
    ASSERT_TRUE(workers.Start(1, "/bin/sleep", {"60"}).ok());
    util::Stopwatch clock;
    workers.Stop(/*graceSeconds=*/60, /*released=*/{});
    EXPECT_LT(clock.Seconds(), 30);  // SIGTERM at once, not after the 60 s grace
    EXPECT_EQ(workers.running(), 0);
}

// A released worker is given its grace to finish and exit on its own.
TEST(LocalWorkers, StopLetsAReleasedWorkerFinish) {
    const std::string marker = std::filesystem::temp_directory_path() /
                               ("rayfarm-local-workers-" + std::to_string(::getpid()));
    std::filesystem::remove(marker);
    LocalWorkers workers;
    ASSERT_TRUE(workers.Start(1, "/bin/sh", {"-c", "sleep 0.5; touch " + marker}).ok());
    ASSERT_TRUE(workers.Owns(workers.pids().front()));
    workers.Stop(/*graceSeconds=*/30, workers.pids());
    EXPECT_TRUE(std::filesystem::exists(marker));
    EXPECT_EQ(workers.running(), 0);
    std::filesystem::remove(marker);
}

}  // namespace
}  // namespace rayfarm::coordinator
