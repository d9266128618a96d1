#include "worker/job_queue.h"

#include <gtest/gtest.h>

#include <future>
#include <thread>

#include "common/util/stopwatch.h"

namespace rayfarm::worker {
namespace {

using std::chrono::milliseconds;

Job JobOf(int tile, int attempt = 0) {
    Job job;
    job.key = {7, tile, attempt};
    return job;
}

TEST(JobQueueTest, HandsJobsOutFirstInFirstOut) {
    JobQueue queue;
    queue.Push(JobOf(3));
    queue.Push(JobOf(1));
    queue.Push(JobOf(2));
    EXPECT_EQ(queue.Pop()->key.tileIndex, 3);
    EXPECT_EQ(queue.Pop()->key.tileIndex, 1);
    EXPECT_EQ(queue.Pop()->key.tileIndex, 2);
    EXPECT_EQ(queue.size(), 0u);
}

TEST(JobQueueTest, StampsJobsWithTheCurrentGeneration) {
    JobQueue queue;
    queue.Push(JobOf(0));
    EXPECT_EQ(queue.Pop()->generation, queue.generation());
    const uint64_t next = queue.StartGeneration();
    EXPECT_EQ(queue.generation(), next);
    queue.Push(JobOf(1));
    EXPECT_EQ(queue.Pop()->generation, next);
}

TEST(JobQueueTest, ANewGenerationDropsTheQueuedJobs) {
    JobQueue queue;
    queue.Push(JobOf(0));
    queue.Push(JobOf(1));
    queue.StartGeneration();
    EXPECT_EQ(queue.size(), 0u);
    queue.Push(JobOf(2));
    EXPECT_EQ(queue.Pop()->key.tileIndex, 2);
}

TEST(JobQueueTest, CancellingAQueuedCopyDropsItAndLeavesTheOrder) {
    JobQueue queue;
    queue.Push(JobOf(0));
    queue.Push(JobOf(1));
    queue.Push(JobOf(2));
    EXPECT_TRUE(queue.Cancel({7, 1, 0}));
    // Dropped here and answered by the caller: the render thread must not answer too.
    EXPECT_FALSE(queue.TakeCancelled({7, 1, 0}));
    EXPECT_EQ(queue.Pop()->key.tileIndex, 0);
    EXPECT_EQ(queue.Pop()->key.tileIndex, 2);
}

TEST(JobQueueTest, CancelNamesOneCopyOfATile) {
    JobQueue queue;
    queue.Push(JobOf(4, 0));
    queue.Push(JobOf(4, 1));
    EXPECT_TRUE(queue.Cancel({7, 4, 1}));
    std::optional<Job> left = queue.Pop();
    EXPECT_EQ(left->key.attempt, 0);
    EXPECT_EQ(queue.size(), 0u);
}

TEST(JobQueueTest, ACopyCancelledWhileRenderingIsAnsweredOnceAsCancelled) {
    JobQueue queue;
    queue.Push(JobOf(5));
    std::optional<Job> taken = queue.Pop();
    EXPECT_FALSE(queue.Cancel(taken->key));
    EXPECT_TRUE(queue.TakeCancelled(taken->key));
    EXPECT_FALSE(queue.TakeCancelled(taken->key));
}

TEST(JobQueueTest, ANewGenerationForgetsPendingCancels) {
    JobQueue queue;
    EXPECT_FALSE(queue.Cancel({7, 5, 0}));
    queue.StartGeneration();
    EXPECT_FALSE(queue.TakeCancelled({7, 5, 0}));
}

TEST(JobQueueTest, PopWaitsForAJob) {
    JobQueue queue;
    std::future<std::optional<Job>> popped =
        std::async(std::launch::async, [&] { return queue.Pop(); });
    EXPECT_EQ(popped.wait_for(milliseconds(50)), std::future_status::timeout);
    queue.Push(JobOf(8));
    std::optional<Job> job = popped.get();
    ASSERT_TRUE(job.has_value());
    EXPECT_EQ(job->key.tileIndex, 8);
}

TEST(JobQueueTest, StopWakesAWaitingPopAndDropsTheQueue) {
    JobQueue queue;
    std::future<std::optional<Job>> popped =
        std::async(std::launch::async, [&] { return queue.Pop(); });
    EXPECT_EQ(popped.wait_for(milliseconds(20)), std::future_status::timeout);
    queue.Stop();
    EXPECT_FALSE(popped.get().has_value());
    queue.Push(JobOf(1));
    EXPECT_FALSE(queue.Pop().has_value());
}

TEST(JobQueueTest, ACancelEndsTheTestDelayEarly) {
    JobQueue queue;
    const farm::TileKey key{7, 2, 0};
    util::Stopwatch clock;
    std::thread canceller([&] {
        std::this_thread::sleep_for(milliseconds(30));
        (void)queue.Cancel(key);
    });
    EXPECT_TRUE(queue.SleepUnlessCancelled(key, milliseconds(20000)));
    canceller.join();
    EXPECT_LT(clock.Seconds(), 10.0);
    EXPECT_TRUE(queue.TakeCancelled(key));
}

TEST(JobQueueTest, ACancelOfAnotherCopyDoesNotEndTheDelay) {
    JobQueue queue;
    EXPECT_FALSE(queue.Cancel({7, 3, 0}));
    util::Stopwatch clock;
    EXPECT_TRUE(queue.SleepUnlessCancelled({7, 2, 0}, milliseconds(50)));
    EXPECT_GE(clock.Seconds(), 0.045);
}

TEST(JobQueueTest, AStopEndsTheTestDelay) {
    JobQueue queue;
    std::thread stopper([&] {
        std::this_thread::sleep_for(milliseconds(30));
        queue.Stop();
    });
    EXPECT_FALSE(queue.SleepUnlessCancelled({7, 2, 0}, milliseconds(20000)));
    stopper.join();
}

}  // namespace
}  // namespace rayfarm::worker
