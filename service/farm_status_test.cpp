#include "service/farm_status.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace rayfarm::service {
namespace {

using std::chrono::milliseconds;

FarmEvent TileEvent(JobId job, const std::string& index) {
    return FarmEvent{.kind = "tile", .job = job, .worker = "w1", .detail = index};
}

TEST(FarmStatusBoardTest, ReadersSeeTheLatestStatusPublished) {
    FarmStatusBoard board;
    EXPECT_EQ(board.Latest(), FarmStatus{});
    FarmStatus status;
    status.workersAlive = 3;
    WorkerStatus worker;  // member by member: g++ 12 warns of the ones a designated list skips
    worker.id = "w1";
    worker.state = "working";
    worker.job = 7;
    status.workers.push_back(worker);
    board.Publish(status);
    EXPECT_EQ(board.Latest(), status);
}

TEST(FarmStatusBoardTest, EventsAreNumberedInOrderAndReadAfterANumber) {
    FarmStatusBoard board;
    board.Emit(TileEvent(1, "0"));
    board.Emit(TileEvent(1, "1"));
    board.Emit(TileEvent(2, "0"));
    EXPECT_EQ(board.LastSequence(), 3u);

    EventBatch all = board.EventsAfter(0, 10, milliseconds(0));
    ASSERT_EQ(all.events.size(), 3u);
    EXPECT_EQ(all.events[0].sequence, 1u);
    EXPECT_EQ(all.events[2].sequence, 3u);
    EXPECT_EQ(all.events[2].job, JobId{2});
    EXPECT_FALSE(all.missed);

    EventBatch rest = board.EventsAfter(1, 1, milliseconds(0));
    ASSERT_EQ(rest.events.size(), 1u);  // the limit holds
    EXPECT_EQ(rest.events[0].detail, "1");
    EXPECT_TRUE(board.EventsAfter(3, 10, milliseconds(0)).events.empty());
}

TEST(FarmStatusBoardTest, KeepsOnlyTheNewestEventsAndTellsAReaderItMissedSome) {
    FarmStatusBoard board(4);
    for (int i = 0; i < 10; ++i) board.Emit(TileEvent(1, std::to_string(i)));
    EventBatch late = board.EventsAfter(2, 100, milliseconds(0));
    EXPECT_TRUE(late.missed);
    ASSERT_EQ(late.events.size(), 4u);
    EXPECT_EQ(late.events.front().sequence, 7u);
    EXPECT_EQ(late.events.back().sequence, 10u);
    // A reader that kept up misses nothing.
    EXPECT_FALSE(board.EventsAfter(8, 100, milliseconds(0)).missed);
}

TEST(FarmStatusBoardTest, AWaitingReaderWakesForTheNextEvent) {
    FarmStatusBoard board;
    std::thread writer([&] {
        std::this_thread::sleep_for(milliseconds(50));
        board.Emit(TileEvent(4, "9"));
    });
    EventBatch batch = board.EventsAfter(0, 10, milliseconds(10000));
    writer.join();
    ASSERT_EQ(batch.events.size(), 1u);
    EXPECT_EQ(batch.events[0].detail, "9");
}

TEST(FarmStatusBoardTest, ClosingWakesEveryReaderForGood) {
    FarmStatusBoard board;
    std::thread closer([&] {
        std::this_thread::sleep_for(milliseconds(50));
        board.Close();
    });
    EventBatch batch = board.EventsAfter(0, 10, milliseconds(10000));
    closer.join();
    EXPECT_TRUE(batch.closed);
    EXPECT_TRUE(batch.events.empty());
    EXPECT_TRUE(board.EventsAfter(0, 10, milliseconds(10000)).closed);  // returns at once
}

TEST(FarmStatusBoardTest, KeepsTheLoopsLastTickFromAnyThread) {
    FarmStatusBoard board;
    EXPECT_FALSE(board.LastTick().has_value());  // the loop has not turned yet
    const FarmStatusBoard::Clock::time_point at{std::chrono::hours(5)};
    std::thread loop([&] { board.Tick(at); });
    loop.join();
    EXPECT_EQ(board.LastTick(), at);
    board.Tick(at + milliseconds(50));
    EXPECT_EQ(board.LastTick(), at + milliseconds(50));
    // The clock's epoch is a time like any other, not "never".
    board.Tick(FarmStatusBoard::Clock::time_point{});
    EXPECT_EQ(board.LastTick(), FarmStatusBoard::Clock::time_point{});
}

}  // namespace
}  // namespace rayfarm::service
