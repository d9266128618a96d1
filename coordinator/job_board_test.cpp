#include "coordinator/job_board.h"

#include <gtest/gtest.h>

#include "coordinator/board_test_support.h"

namespace rayfarm::coordinator {
namespace {

// Render ids of the jobs in these tests.
constexpr uint64_t kLarge = 0x1a;
constexpr uint64_t kSmall = 0x5b;
constexpr uint64_t kOther = 0x0c;

farm::TileKey Key(uint64_t job, int tile, int attempt) { return {job, tile, attempt}; }
Order DealOf(const std::string& peer, uint64_t job, int tile, int attempt) {
    return Order{Order::Kind::kDeal, peer, Key(job, tile, attempt)};
}
Order CancelOf(const std::string& peer, uint64_t job, int tile, int attempt) {
    return Order{Order::Kind::kCancel, peer, Key(job, tile, attempt)};
}

class JobBoardTest : public ::testing::Test {
protected:
    void Join(const std::string& peer, int credits) { JoinWithCredit(board_, peer, credits); }
    void Finish(const std::string& peer, const farm::TileKey& key) {
        FinishCopy(board_, peer, key);
    }
    // Every copy dealt in `orders` comes back done.
    void FinishAll(const std::vector<Order>& orders) {
        for (const Order& order : orders) {
            if (order.kind == Order::Kind::kDeal) Finish(order.peer, order.key);
        }
    }

    FakeClock clock_;
    JobBoard board_{clock_.Function()};
};

TEST_F(JobBoardTest, WorkersJoinOnceAndKeepTheirCreditAcrossJobs) {
    Join("a", 1);
    board_.Add(kLarge, 1, {});
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", kLarge, 0, 1)}));
    Finish("a", Key(kLarge, 0, 1));
    EXPECT_EQ(board_.StateOf(kLarge), JobState::kDone);
    // A job submitted later: the worker already on the board takes it, on the credit its
    // answer to the first job brought back.
    TileBook& next = board_.Add(kSmall, 2, {});
    EXPECT_TRUE(next.Knows("a"));
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", kSmall, 0, 1)}));
    EXPECT_EQ(board_.Credits("a"), 0);
    EXPECT_EQ(board_.InFlight("a"), 1);
}

TEST_F(JobBoardTest, AJobAddedWhileWorkersHoldCreditIsDealtAtOnce) {
    Join("a", 3);
    board_.Add(kLarge, 1, {});
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", kLarge, 0, 1)}));
    EXPECT_EQ(board_.Credits("a"), 2) << "idle credit, nothing left to deal";
    board_.Add(kSmall, 2, {});
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{DealOf("a", kSmall, 0, 1), DealOf("a", kSmall, 1, 1)}));
}

TEST_F(JobBoardTest, TheRunnableJobOfHighestPriorityIsDealtFirst) {
    Join("a", 3);
    board_.Add(kLarge, 4, {}, 0);
    board_.Add(kSmall, 2, {}, 5);
    board_.Deal();
    // The urgent job's two tiles, then the other's, as credit allows.
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{DealOf("a", kSmall, 0, 1), DealOf("a", kSmall, 1, 1),
                                  DealOf("a", kLarge, 0, 1)}));
}

TEST_F(JobBoardTest, APriorityChangeTakesEffectAtTheNextDeal) {
    Join("a", 1);
    board_.Add(kLarge, 3, {});
    board_.Add(kSmall, 3, {});
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", kLarge, 0, 1)}))
        << "equal priority, nothing in flight: the first submitted";
    ASSERT_TRUE(board_.SetPriority(kSmall, 1));
    Finish("a", Key(kLarge, 0, 1));
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", kSmall, 0, 1)}));
    EXPECT_FALSE(board_.SetPriority(0x999, 1)) << "no such job";
}

// The policy (fewest copies in flight among equal priorities): a small job submitted behind
// a large one gets half the workers from their next free credit, and is done long before.
TEST_F(JobBoardTest, ASmallJobBehindALargeOneOfEqualPriorityFinishesLongBeforeIt) {
    const int largeTiles = 100, smallTiles = 8;
    for (const char* peer : {"w0", "w1", "w2", "w3"}) Join(peer, 1);
    const TileBook& large = board_.Add(kLarge, largeTiles, {});
    board_.Deal();
    std::vector<Order> out = board_.TakeOrders();
    EXPECT_EQ(out.size(), 4u) << "the large job has every worker";
    const TileBook& small = board_.Add(kSmall, smallTiles, {});
    int tick = 0, smallDoneAt = -1, largeDoneWhenSmallWas = -1;
    // Each tick every worker finishes its tile (all tiles cost the same) and is dealt again.
    while (!large.Complete() && tick < 1000) {
        ++tick;
        clock_.Advance(1);
        FinishAll(out);
        if (small.Complete() && smallDoneAt < 0) {
            smallDoneAt = tick;
            largeDoneWhenSmallWas = large.tilesDone();
        }
        board_.Deal();
        out = board_.TakeOrders();
        if (!small.Complete() && small.HasPending()) {
            EXPECT_EQ(small.InFlight(), 2) << "tick " << tick << ": the workers are shared evenly";
            EXPECT_EQ(large.InFlight(), 2) << "tick " << tick;
        }
    }
    ASSERT_TRUE(small.Complete());
    // 8 tiles on 2 of 4 workers: 4 ticks after it came; the large job needs about 27.
    EXPECT_EQ(smallDoneAt, smallTiles / 2 + 1);
    EXPECT_GE(tick, (largeTiles + smallTiles) / 4);
    EXPECT_LT(largeDoneWhenSmallWas, largeTiles / 5);
}

TEST_F(JobBoardTest, PauseKeepsFinishedTilesLetsCopiesInFlightCountAndDealsNoMore) {
    Join("a", 2);
    TileBook& paused = board_.Add(kLarge, 4, {});
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{DealOf("a", kLarge, 0, 1), DealOf("a", kLarge, 1, 1)}));
    Finish("a", Key(kLarge, 0, 1));
    ASSERT_TRUE(board_.Pause(kLarge));
    EXPECT_FALSE(board_.Pause(kLarge)) << "already paused";
    EXPECT_EQ(board_.StateOf(kLarge), JobState::kPaused);
    board_.Deal();
    EXPECT_TRUE(board_.TakeOrders().empty()) << "a has credit, but the job deals no more";
    // The copy in flight finishes and counts: its work is not thrown away.
    Finish("a", Key(kLarge, 1, 1));
    EXPECT_EQ(paused.tilesDone(), 2);
    // Meanwhile the workers serve the other jobs.
    board_.Add(kOther, 1, {});
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", kOther, 0, 1)}));
    ASSERT_TRUE(board_.Resume(kLarge));
    EXPECT_FALSE(board_.Resume(kLarge));
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", kLarge, 2, 1)}));
    EXPECT_EQ(paused.tilesDone(), 2) << "the finished tiles were kept";
}

TEST_F(JobBoardTest, CancelFreesTheWorkersWithinOneTileAndFencesTheJob) {
    Join("a", 1);
    Join("b", 1);
    board_.Add(kLarge, 4, {});
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{DealOf("a", kLarge, 0, 1), DealOf("b", kLarge, 1, 1)}));
    board_.Add(kSmall, 2, {});
    ASSERT_TRUE(board_.Cancel(kLarge, "cancelled by its owner"));
    EXPECT_EQ(board_.StateOf(kLarge), JobState::kCancelled);
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{CancelOf("a", kLarge, 0, 1), CancelOf("b", kLarge, 1, 1)}));
    EXPECT_EQ(board_.InFlight("a"), 0);
    // a stops at once (TileFailed{cancelled}); b had just finished and sends its pixels. Both
    // are fenced, and each brings back the one credit the cancelled copy took.
    EXPECT_FALSE(board_.Answer("a", Key(kLarge, 0, 1)));
    EXPECT_FALSE(board_.Answer("b", Key(kLarge, 1, 1)));
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{DealOf("a", kSmall, 0, 1), DealOf("b", kSmall, 1, 1)}));
    // Later answers for the cancelled job buy nothing.
    EXPECT_FALSE(board_.Answer("b", Key(kLarge, 1, 1)));
    EXPECT_FALSE(board_.Answer("b", Key(kLarge, 2, 1)));
    EXPECT_EQ(board_.Credits("b"), 0);
    EXPECT_FALSE(board_.Cancel(kLarge, "again"));
    EXPECT_FALSE(board_.Resume(kLarge));
    EXPECT_FALSE(board_.SetPriority(kLarge, 9));
}

TEST_F(JobBoardTest, APausedJobCanBeCancelled) {
    Join("a", 1);
    board_.Add(kLarge, 2, {});
    board_.Deal();
    board_.TakeOrders();
    ASSERT_TRUE(board_.Pause(kLarge));
    ASSERT_TRUE(board_.Cancel(kLarge, "no longer wanted"));
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{CancelOf("a", kLarge, 0, 1)}));
}

TEST_F(JobBoardTest, AWorkerBlockedForOneJobStillWorksForTheOthers) {
    Join("a", 2);
    TileBook& unloadable = board_.Add(kLarge, 2, {});
    TileBook& fine = board_.Add(kSmall, 2, {});
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{DealOf("a", kLarge, 0, 1), DealOf("a", kSmall, 0, 1)}));
    unloadable.Block("a", "it cannot load the scene");
    EXPECT_TRUE(unloadable.Blocked("a"));
    EXPECT_FALSE(fine.Blocked("a"));
    // Its failure for the blocked job is dropped, but brings its credit back for the other.
    EXPECT_FALSE(board_.Answer("a", Key(kLarge, 0, 1)));
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", kSmall, 1, 1)}));
    // Another worker takes the blocked job's tiles; the first one stays blocked if it comes
    // back under the same handle.
    Join("b", 2);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{DealOf("b", kLarge, 0, 2), DealOf("b", kLarge, 1, 1)}));
    board_.Leave("a");
    Join("a", 1);
    EXPECT_TRUE(unloadable.Blocked("a"));
    EXPECT_FALSE(fine.Blocked("a"));
}

TEST_F(JobBoardTest, AnswersForUnknownAndForgottenJobsAreFencedAndEarnNothing) {
    Join("a", 2);
    board_.Add(kLarge, 2, {});
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{DealOf("a", kLarge, 0, 1), DealOf("a", kLarge, 1, 1)}));
    EXPECT_FALSE(board_.Answer("a", Key(0x999, 0, 1))) << "no such job";
    EXPECT_EQ(board_.Credits("a"), 0);
    Finish("a", Key(kLarge, 0, 1));
    EXPECT_FALSE(board_.Answer("a", Key(kLarge, 0, 1))) << "a replay";
    EXPECT_EQ(board_.Credits("a"), 1);
    Finish("a", Key(kLarge, 1, 1));
    EXPECT_EQ(board_.StateOf(kLarge), JobState::kDone);
    board_.Forget(kLarge);
    EXPECT_EQ(board_.StateOf(kLarge), std::nullopt);
    EXPECT_EQ(board_.Book(kLarge), nullptr);
    EXPECT_FALSE(board_.Answer("a", Key(kLarge, 1, 1)));
    EXPECT_FALSE(board_.Answer("stranger", Key(kLarge, 1, 1)));
}

TEST_F(JobBoardTest, AHoarderLosesAPausedJobsTileAtItsDeadline) {
    TileBookRules rules;
    rules.tileTimeoutSeconds = 10;
    rules.speculate = false;
    Join("a", 1);
    Join("b", 1);
    board_.Add(kLarge, 1, rules);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", kLarge, 0, 1)}));
    ASSERT_TRUE(board_.Pause(kLarge));
    clock_.Advance(11);
    ASSERT_TRUE(board_.ExpireDeadlines().ok());
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{CancelOf("a", kLarge, 0, 1)}));
    board_.Deal();
    EXPECT_TRUE(board_.TakeOrders().empty()) << "requeued, but paused";
    ASSERT_TRUE(board_.Resume(kLarge));
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("b", kLarge, 0, 2)}));
}

TEST_F(JobBoardTest, AJobWhoseTileFailsTooOftenFailsAloneAndTheOthersGoOn) {
    TileBookRules once;
    once.maxTileAttempts = 1;
    Join("a", 2);
    board_.Add(kLarge, 2, once);
    TileBook& other = board_.Add(kSmall, 1, {});
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{DealOf("a", kLarge, 0, 1), DealOf("a", kSmall, 0, 1)}));
    ASSERT_TRUE(board_.Answer("a", Key(kLarge, 0, 1)));
    EXPECT_FALSE(board_.Fail("a", Key(kLarge, 0, 1), "out of memory").ok());
    EXPECT_EQ(board_.StateOf(kLarge), JobState::kFailed);
    Finish("a", Key(kSmall, 0, 1));
    EXPECT_TRUE(other.Complete());
    board_.Deal();
    EXPECT_TRUE(board_.TakeOrders().empty()) << "the failed job deals no more";
}

TEST_F(JobBoardTest, ABackupNeverTakesCreditAPendingTileOfAnotherJobWants) {
    TileBookRules rules;
    rules.speculateAfterSeconds = 1;
    Join("a", 1);
    Join("b", 1);
    board_.Add(kLarge, 1, rules);
    board_.Add(kSmall, 2, rules);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{DealOf("a", kLarge, 0, 1), DealOf("b", kSmall, 0, 1)}));
    clock_.Advance(5);  // a's copy is a straggler by now
    Finish("b", Key(kSmall, 0, 1));
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("b", kSmall, 1, 1)}));
    clock_.Advance(1);
    Finish("b", Key(kSmall, 1, 1));
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("b", kLarge, 0, 2)}))
        << "nothing pending anywhere: the straggler's backup";
}

TEST_F(JobBoardTest, AWorkerThatLeavesLosesItsCopiesOfEveryJob) {
    Join("a", 2);
    TileBook& first = board_.Add(kLarge, 1, {});
    TileBook& second = board_.Add(kSmall, 1, {});
    board_.Deal();
    board_.TakeOrders();
    EXPECT_EQ(board_.InFlight("a"), 2);
    board_.Leave("a");
    EXPECT_FALSE(board_.Knows("a"));
    EXPECT_EQ(first.InFlight(), 0);
    EXPECT_EQ(second.InFlight(), 0);
    Join("b", 2);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{DealOf("b", kLarge, 0, 2), DealOf("b", kSmall, 0, 2)}));
}

TEST_F(JobBoardTest, CreditIsCappedAcrossEveryJob) {
    Join("greedy", kMaxCreditRequest);
    board_.Add(kLarge, kMaxWorkerCredits, {});
    board_.Add(kSmall, kMaxWorkerCredits, {});
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders().size(), size_t(kMaxWorkerCredits));
    ASSERT_TRUE(board_.Credit("greedy", kMaxCreditRequest));
    EXPECT_EQ(board_.Credits("greedy"), 0) << "it holds the most it may, of two jobs";
    EXPECT_EQ(board_.Book(kLarge)->InFlight(), kMaxWorkerCredits / 2);
}

}  // namespace
}  // namespace rayfarm::coordinator
