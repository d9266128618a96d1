#include "coordinator/tile_book.h"

#include <gtest/gtest.h>

#include "coordinator/board_test_support.h"
#include "coordinator/job_board.h"

namespace rayfarm::coordinator {
namespace {

constexpr uint64_t kRender = 0xabc;

farm::TileKey Key(int tile, int attempt) { return farm::TileKey{kRender, tile, attempt}; }

Order DealOf(const std::string& peer, int tile, int attempt) {
    return Order{Order::Kind::kDeal, peer, Key(tile, attempt)};
}
Order CancelOf(const std::string& peer, int tile, int attempt) {
    return Order{Order::Kind::kCancel, peer, Key(tile, attempt)};
}
Order RenderHereOf(int tile) { return Order{Order::Kind::kRenderHere, "", Key(tile, 0)}; }
Order DiscardOf(const std::string& peer, int tile) {
    return Order{Order::Kind::kDiscard, peer, Key(tile, 0)};
}

// One render's rules, on a board with that one job: what `rayfarm render` runs.
class TileBookTest : public ::testing::Test {
protected:
    TileBook& MakeBook(int tiles, TileBookRules rules = {}) {
        return board_.Add(kRender, tiles, rules);
    }
    void Join(const std::string& peer, int credits) { JoinWithCredit(board_, peer, credits); }
    void Finish(const std::string& peer, const farm::TileKey& key) {
        FinishCopy(board_, peer, key);
    }

    FakeClock clock_;
    JobBoard board_{clock_.Function()};
};

TEST_F(TileBookTest, DealsInTheGivenOrderSkippingDoneTilesAndRequeuedTilesFirst) {
    TileBook& book = MakeBook(5);
    book.MarkDone(3);
    book.SetDealOrder({4, 3, 0, 2, 1});
    Join("a", 2);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", 4, 1), DealOf("a", 0, 1)}));
    board_.Leave("a");  // its two tiles go back to the front of the queue
    Join("b", 4);
    board_.Deal();
    const std::vector<Order> orders = board_.TakeOrders();
    ASSERT_EQ(orders.size(), 4u);
    EXPECT_EQ(orders[2], DealOf("b", 2, 1));
    EXPECT_EQ(orders[3], DealOf("b", 1, 1));
}

TEST_F(TileBookTest, DealsToTheWorkerWithMostCreditUntilCreditRunsOut) {
    TileBook& book = MakeBook(4);
    Join("a", 2);
    Join("b", 1);
    board_.Deal();
    // a (2 credits) first, then a tie at one credit each goes to the first by name.
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{DealOf("a", 0, 1), DealOf("a", 1, 1), DealOf("b", 2, 1)}));
    EXPECT_EQ(book.InFlight("a"), 2);
    EXPECT_EQ(book.InFlight("b"), 1);
    board_.Deal();  // no credit left: nothing more
    EXPECT_TRUE(board_.TakeOrders().empty());
    EXPECT_FALSE(book.Complete());
}

TEST_F(TileBookTest, AnAnswerReturnsCreditButNeverMoreThanGranted) {
    TileBook& book = MakeBook(3);
    Join("a", 1);
    EXPECT_FALSE(board_.Credit("a", -1));
    EXPECT_FALSE(board_.Credit("a", kMaxCreditRequest + 1));
    EXPECT_FALSE(board_.Credit("stranger", 1));
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 1)}));
    Finish("a", Key(0, 1));
    EXPECT_EQ(book.tilesDone(), 1);
    // A second answer (a duplicate) is fenced and returns no credit beyond the one granted.
    EXPECT_FALSE(board_.Answer("a", Key(0, 1)));
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", 1, 1)}));
    board_.Deal();
    EXPECT_TRUE(board_.TakeOrders().empty());
}

TEST_F(TileBookTest, ADeadWorkersTilesGoBackToTheFrontOfTheQueue) {
    TileBook& book = MakeBook(4);
    Join("a", 2);
    board_.Deal();
    board_.TakeOrders();  // a holds tiles 0 and 1
    board_.Leave("a");
    EXPECT_EQ(book.counters().tilesRequeued, 2);
    EXPECT_FALSE(book.Knows("a"));
    Join("b", 4);
    board_.Deal();
    const std::vector<Order> orders = board_.TakeOrders();
    ASSERT_EQ(orders.size(), 4u);
    // The requeued tiles come first, as second attempts.
    EXPECT_EQ(orders[0].key.attempt, 2);
    EXPECT_EQ(orders[1].key.attempt, 2);
    EXPECT_EQ(orders[2], DealOf("b", 2, 1));
    EXPECT_EQ(orders[3], DealOf("b", 3, 1));
}

TEST_F(TileBookTest, LateAndForeignAnswersAreFenced) {
    TileBook& book = MakeBook(2);
    Join("a", 1);
    board_.Deal();
    board_.TakeOrders();
    board_.Leave("a");  // declared dead while it rendered tile 0, attempt 1
    Join("a", 1);       // ...and back on a new connection under the same handle
    Join("b", 1);
    board_.Deal();
    board_.TakeOrders();
    EXPECT_FALSE(board_.Answer("a", Key(0, 1)));                         // the old attempt: fenced
    EXPECT_FALSE(board_.Answer("a", farm::TileKey{kRender + 1, 0, 2}));  // another render
    EXPECT_FALSE(board_.Answer("a", Key(7, 1)));                         // no such tile
    EXPECT_FALSE(board_.Answer("a", Key(-1, 1)));
    EXPECT_FALSE(board_.Answer("stranger", Key(0, 2)));
    EXPECT_EQ(book.tilesDone(), 0);
}

TEST_F(TileBookTest, AStragglerGetsABackupCopyAndTheFirstResultWins) {
    TileBookRules rules;
    rules.speculateAfterSeconds = 2;
    rules.speculateMedianMultiple = 3;
    TileBook& book = MakeBook(2, rules);
    Join("a", 1);
    Join("b", 1);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 1), DealOf("b", 1, 1)}));
    clock_.Advance(0.5);
    Finish("b", Key(1, 1));  // the median is now 0.5 s: the threshold stays the 2 s floor
    board_.Deal();
    EXPECT_TRUE(board_.TakeOrders().empty()) << "tile 0 has been out only 0.5 s";
    clock_.Advance(1.4);
    board_.Deal();
    EXPECT_TRUE(board_.TakeOrders().empty()) << "1.9 s is still under the floor";
    clock_.Advance(0.2);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("b", 0, 2)}));
    EXPECT_EQ(book.counters().backupCopies, 1);
    Finish("b", Key(0, 2));
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{CancelOf("a", 0, 1)}));
    EXPECT_EQ(book.counters().backupWins, 1);
    EXPECT_TRUE(book.Complete());
    EXPECT_FALSE(board_.Answer("a", Key(0, 1))) << "the loser's result is fenced";
}

TEST_F(TileBookTest, NoBackupWhenSpeculationIsOff) {
    TileBookRules rules;
    rules.speculate = false;
    MakeBook(1, rules);
    Join("a", 1);
    Join("b", 1);
    board_.Deal();
    board_.TakeOrders();
    clock_.Advance(1000);
    board_.Deal();
    EXPECT_TRUE(board_.TakeOrders().empty());
}

TEST_F(TileBookTest, ACopyPastItsDeadlineIsCancelledAndDealtElsewhere) {
    TileBookRules rules;
    rules.tileTimeoutSeconds = 10;
    rules.speculate = false;
    TileBook& book = MakeBook(1, rules);
    Join("a", 2);
    Join("b", 1);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 1)}));
    clock_.Advance(10);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_TRUE(board_.TakeOrders().empty()) << "exactly at the deadline is not past it";
    clock_.Advance(0.5);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{CancelOf("a", 0, 1)}));
    EXPECT_EQ(book.counters().tilesTimedOut, 1);
    EXPECT_EQ(book.counters().tileFailures, 1);
    // a comes first among equals, but the tile just failed on a: b gets it.
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("b", 0, 2)}));
}

TEST_F(TileBookTest, AWorkerThatKeepsFailingIsBlocked) {
    TileBookRules rules;
    rules.maxTileAttempts = 2;
    TileBook& book = MakeBook(4, rules);
    Join("a", 2);
    Join("b", 1);
    board_.Deal();
    board_.TakeOrders();  // a: tiles 0, 1; b: tile 2
    ASSERT_TRUE(board_.Answer("a", Key(0, 1)));
    ASSERT_TRUE(board_.Fail("a", Key(0, 1), "boom").ok());
    EXPECT_FALSE(book.Blocked("a"));
    ASSERT_TRUE(board_.Answer("a", Key(1, 1)));
    ASSERT_TRUE(board_.Fail("a", Key(1, 1), "boom").ok());
    EXPECT_TRUE(book.Blocked("a"));
    EXPECT_EQ(book.UsableWorkers(), 1);
    ASSERT_TRUE(board_.Credit("b", 3));
    board_.Deal();  // a has its two credits back, but gets nothing
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{DealOf("b", 1, 2), DealOf("b", 0, 2), DealOf("b", 3, 1)}));
}

TEST_F(TileBookTest, ATileThatFailsTooOftenFailsTheRender) {
    TileBookRules rules;
    rules.maxTileAttempts = 2;
    MakeBook(1, rules);
    Join("a", 1);
    Join("b", 1);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 1)}));
    ASSERT_TRUE(board_.Answer("a", Key(0, 1)));
    ASSERT_TRUE(board_.Fail("a", Key(0, 1), "first").ok());
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("b", 0, 2)}));
    ASSERT_TRUE(board_.Answer("b", Key(0, 2)));
    Status status = board_.Fail("b", Key(0, 2), "second");
    ASSERT_FALSE(status.ok());
    EXPECT_NE(status.message().find("tile 0 failed 2 times"), std::string::npos)
        << status.message();
    EXPECT_NE(status.message().find("name-of-b: second"), std::string::npos) << status.message();
    EXPECT_NE(status.message().find(" on 2 workers;"), std::string::npos) << status.message();
}

// The coordinator's own word (a deadline it saw pass) may end a render that one worker holds:
// the message counts that one worker in the singular.
TEST_F(TileBookTest, ATileThatTimesOutOnItsOnlyWorkerSaysOneWorker) {
    TileBookRules rules;
    rules.maxTileAttempts = 2;
    rules.tileTimeoutSeconds = 10;
    rules.speculate = false;
    TileBook& book = MakeBook(1, rules);
    Join("a", 1);
    Status status = Status::Ok();
    for (int attempt = 1; attempt <= 2 && status.ok(); ++attempt) {
        board_.Deal();
        EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", 0, attempt)}));
        clock_.Advance(11);
        status = book.ExpireDeadlines();
        board_.TakeOrders();                  // the cancel
        board_.Answer("a", Key(0, attempt));  // its late answer gives the credit back
    }
    ASSERT_FALSE(status.ok());
    EXPECT_NE(status.message().find("failed 2 times on 1 worker;"), std::string::npos)
        << status.message();
}

TEST_F(TileBookTest, AFailedTileGoesBackToItsWorkerWhenNoOtherIsLeft) {
    MakeBook(1);
    Join("a", 1);
    board_.Deal();
    board_.TakeOrders();
    ASSERT_TRUE(board_.Answer("a", Key(0, 1)));
    ASSERT_TRUE(board_.Fail("a", Key(0, 1), "flaky").ok());
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 2)}));
}

TEST_F(TileBookTest, WhileABackupRunsAFailedCopyIsNotRequeued) {
    TileBookRules rules;
    rules.speculateAfterSeconds = 1;
    TileBook& book = MakeBook(1, rules);
    Join("a", 1);
    Join("b", 1);
    board_.Deal();
    board_.TakeOrders();
    clock_.Advance(1);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("b", 0, 2)}));
    ASSERT_TRUE(board_.Answer("a", Key(0, 1)));
    ASSERT_TRUE(board_.Fail("a", Key(0, 1), "boom").ok());
    EXPECT_EQ(book.counters().tilesRequeued, 0) << "the backup copy is the retry";
    Finish("b", Key(0, 2));
    EXPECT_TRUE(book.Complete());
}

TEST_F(TileBookTest, ABadResultBlocksItsWorkerAndItsTilesGoElsewhere) {
    TileBook& book = MakeBook(4);
    Join("a", 2);
    Join("b", 1);
    board_.Deal();
    board_.TakeOrders();  // a: tiles 0, 1; b: tile 2
    ASSERT_TRUE(board_.Answer("a", Key(0, 1)));
    board_.Reject("a", Key(0, 1), "pixel 3 is (nan, 0, 0)");
    EXPECT_TRUE(book.Blocked("a"));
    EXPECT_EQ(book.InFlight("a"), 0) << "every copy of a blocked worker is void";
    EXPECT_EQ(book.counters().resultsRejected, 1);
    EXPECT_EQ(book.counters().tileFailures, 0) << "the tile is not at fault";
    EXPECT_FALSE(board_.Answer("a", Key(1, 1))) << "its other copy is fenced";
    ASSERT_TRUE(board_.Credit("a", 4));
    ASSERT_TRUE(board_.Credit("b", 3));
    board_.Deal();  // a gets nothing more; tiles 0 and 1 go to b first, as second attempts
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{DealOf("b", 1, 2), DealOf("b", 0, 2), DealOf("b", 3, 1)}));
}

TEST_F(TileBookTest, FencedAnswersEarnNoCredit) {
    MakeBook(3);
    Join("a", 1);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 1)}));
    // Answers to copies the book never dealt a: another render, another tile, a replay.
    EXPECT_FALSE(board_.Answer("a", farm::TileKey{kRender + 1, 0, 1}));
    EXPECT_FALSE(board_.Answer("a", Key(1, 1)));
    EXPECT_FALSE(board_.Answer("a", Key(0, 7)));
    board_.Deal();
    EXPECT_TRUE(board_.TakeOrders().empty()) << "no credit came back";
    Finish("a", Key(0, 1));
    EXPECT_FALSE(board_.Answer("a", Key(0, 1)));  // the same result again
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", 1, 1)}));
    board_.Deal();
    EXPECT_TRUE(board_.TakeOrders().empty()) << "one credit, however often it answers";
}

TEST_F(TileBookTest, TheAnswerToACancelledCopyReturnsItsCreditOnce) {
    TileBookRules rules;
    rules.speculateAfterSeconds = 1;
    MakeBook(2, rules);
    Join("a", 1);
    Join("b", 1);
    board_.Deal();
    board_.TakeOrders();  // a: tile 0; b: tile 1
    Finish("b", Key(1, 1));
    clock_.Advance(1);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("b", 0, 2)}));
    Finish("b", Key(0, 2));
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{CancelOf("a", 0, 1)}));
    EXPECT_EQ(board_.Credits("a"), 0);
    EXPECT_FALSE(board_.Answer("a", Key(0, 1)));  // its TileFailed{cancelled}: fenced, but owed
    EXPECT_EQ(board_.Credits("a"), 1);
    ASSERT_TRUE(board_.Credit("a", 1));
    EXPECT_EQ(board_.Credits("a"), 2);
    EXPECT_FALSE(board_.Answer("a", Key(0, 1)));  // a replay is owed nothing
    EXPECT_EQ(board_.Credits("a"), 2);
}

TEST_F(TileBookTest, CreditIsCappedPerWorker) {
    TileBook& book = MakeBook(2 * kMaxWorkerCredits + 10);
    Join("greedy", kMaxCreditRequest);
    ASSERT_TRUE(board_.Credit("greedy", kMaxCreditRequest));  // asking twice gets no more
    Join("honest", 2);
    board_.Deal();
    const std::vector<Order> orders = board_.TakeOrders();
    EXPECT_EQ(book.InFlight("greedy"), kMaxWorkerCredits);
    EXPECT_EQ(book.InFlight("honest"), 2);
    EXPECT_EQ(orders.size(), size_t(kMaxWorkerCredits + 2));
    EXPECT_EQ(board_.Credits("greedy"), 0);
    // Answering returns credit up to the cap, never past it.
    for (int tile = 0; tile < 5; ++tile) Finish("greedy", Key(tile, 1));
    EXPECT_EQ(board_.Credits("greedy"), 5);
    ASSERT_TRUE(board_.Credit("greedy", kMaxCreditRequest));
    EXPECT_EQ(board_.Credits("greedy") + book.InFlight("greedy"), kMaxWorkerCredits);
}

TEST_F(TileBookTest, OneWorkersFailuresNeverFailTheRender) {
    TileBookRules rules;
    rules.maxTileAttempts = 3;
    TileBook& book = MakeBook(1, rules);
    Join("liar", 1);
    for (int attempt = 1; attempt <= 3; ++attempt) {
        board_.Deal();
        ASSERT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("liar", 0, attempt)}));
        ASSERT_TRUE(board_.Answer("liar", Key(0, attempt)));
        EXPECT_TRUE(board_.Fail("liar", Key(0, attempt), "forged").ok())
            << "one peer's word, however often said, is not independent agreement";
    }
    EXPECT_TRUE(book.Blocked("liar")) << "its claims count against it";
    Join("honest", 1);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("honest", 0, 4)}));
}

TEST_F(TileBookTest, AHoarderLosesItsTilesAtTheDefaultDeadline) {
    TileBookRules rules;
    rules.speculate = false;  // the deadline alone
    TileBook& book = MakeBook(2, rules);
    Join("hoarder", 1);
    Join("honest", 1);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{DealOf("hoarder", 0, 1), DealOf("honest", 1, 1)}));
    clock_.Advance(1);
    Finish("honest", Key(1, 1));  // the median is 1 s: the deadline is the 60 s floor
    clock_.Advance(59);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_TRUE(board_.TakeOrders().empty()) << "60 s is not past the deadline";
    clock_.Advance(0.5);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{CancelOf("hoarder", 0, 1)}));
    EXPECT_EQ(book.counters().tilesTimedOut, 1);
    EXPECT_EQ(book.counters().tileFailures, 0) << "a slow or hoarded tile is not broken";
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("honest", 0, 2)}));
}

TEST_F(TileBookTest, TheDefaultDeadlineFollowsTheMedianAndDoublesPerExpiry) {
    TileBookRules rules;
    rules.speculate = false;
    TileBook& book = MakeBook(2, rules);
    Join("a", 1);
    Join("b", 1);
    board_.Deal();
    board_.TakeOrders();  // a: tile 0; b: tile 1
    clock_.Advance(10);
    Finish("a", Key(0, 1));  // median 10 s: the deadline is 20 x 10 = 200 s
    clock_.Advance(190);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_TRUE(board_.TakeOrders().empty()) << "b's copy is 200 s old: not past";
    clock_.Advance(1);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{CancelOf("b", 1, 1)}));
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", 1, 2)}));
    // The tile expired once: its next copy has twice as long, so an honestly heavy tile ends.
    clock_.Advance(399);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_TRUE(board_.TakeOrders().empty());
    Finish("a", Key(1, 2));
    EXPECT_TRUE(book.Complete());
}

TEST_F(TileBookTest, BeforeAnyTileIsDoneTheFloorAppliesAndCountsAgainstNobody) {
    TileBookRules rules;
    rules.speculate = false;
    rules.maxTileAttempts = 1;
    TileBook& book = MakeBook(1, rules);
    Join("a", 1);
    board_.Deal();
    board_.TakeOrders();
    clock_.Advance(kDefaultDeadlineFloorSeconds + 1);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{CancelOf("a", 0, 1)}));
    EXPECT_FALSE(book.Blocked("a")) << "no pace to measure it by: the render may just be heavy";
    EXPECT_FALSE(board_.Answer("a", Key(0, 1)));  // it answers the cancel: its credit comes back
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 2)}));
}

TEST_F(TileBookTest, AHoarderIsBlockedOnceTheFarmHasAPace) {
    TileBookRules rules;
    rules.speculate = false;
    rules.maxTileAttempts = 2;
    TileBook& book = MakeBook(4, rules);
    Join("honest", 1);
    Join("hoarder", 2);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{DealOf("hoarder", 0, 1), DealOf("hoarder", 1, 1),
                                  DealOf("honest", 2, 1)}));
    clock_.Advance(1);
    Finish("honest", Key(2, 1));
    clock_.Advance(kDefaultDeadlineFloorSeconds);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_TRUE(book.Blocked("hoarder")) << "two expiries, measured against a 1 s median";
    board_.Deal();  // requeued tiles first
    EXPECT_EQ(board_.TakeOrders(),
              (std::vector<Order>{CancelOf("hoarder", 0, 1), CancelOf("hoarder", 1, 1),
                                  DealOf("honest", 1, 2)}));
}

TEST_F(TileBookTest, ReadyWorkersCountsThoseGrantedCredit) {
    TileBook& book = MakeBook(1);
    board_.Join("a", "w1");
    board_.Join("b", "w2");
    EXPECT_EQ(board_.ReadyWorkers(), 0);
    EXPECT_EQ(book.UsableWorkers(), 2);
    ASSERT_TRUE(board_.Credit("a", 2));
    EXPECT_EQ(board_.ReadyWorkers(), 1);
}

}  // namespace
}  // namespace rayfarm::coordinator

namespace rayfarm::coordinator {
namespace {

TEST_F(TileBookTest, TilesMarkedDoneFromAJournalAreNeverDealt) {
    TileBook& book = MakeBook(4);
    book.MarkDone(0);
    book.MarkDone(2);
    EXPECT_EQ(book.tilesDone(), 2);
    Join("a", 4);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", 1, 1), DealOf("a", 3, 1)}));
    Finish("a", Key(1, 1));
    Finish("a", Key(3, 1));
    EXPECT_TRUE(book.Complete());
}

}  // namespace
}  // namespace rayfarm::coordinator

// --- exact verification (--verify) ---

namespace rayfarm::coordinator {
namespace {

TileBookRules VerifyAll() {
    TileBookRules rules;
    rules.verifyFraction = 1;
    return rules;
}

TEST_F(TileBookTest, WithoutVerificationEveryResultGoesStraightIntoTheImage) {
    TileBook& book = MakeBook(2);
    Join("a", 2);
    board_.Deal();
    board_.TakeOrders();
    ASSERT_TRUE(board_.Answer("a", Key(0, 1)));
    EXPECT_EQ(board_.Accept("a", Key(0, 1)), Verdict::kIntoImage);
    EXPECT_FALSE(book.Verifies(0));
    EXPECT_EQ(book.tilesDone(), 1);
}

TEST_F(TileBookTest, AVerifiedTileIsHeldUntilAnotherWorkerAgrees) {
    TileBook& book = MakeBook(1, VerifyAll());
    Join("a", 1);
    Join("b", 0);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 1)}));
    ASSERT_TRUE(board_.Answer("a", Key(0, 1)));
    EXPECT_EQ(board_.Accept("a", Key(0, 1)), Verdict::kHold);
    EXPECT_EQ(book.tilesDone(), 0) << "held, not in the image";
    board_.Deal();
    // a has credit again, but a check must be another worker's: it waits for b.
    EXPECT_TRUE(board_.TakeOrders().empty());
    ASSERT_TRUE(board_.Credit("b", 1));
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("b", 0, 2)}));
    ASSERT_TRUE(board_.Answer("b", Key(0, 2)));
    EXPECT_EQ(board_.Accept("b", Key(0, 2)), Verdict::kCompare);
    book.Checked(0, true);
    EXPECT_TRUE(book.Complete());
    EXPECT_EQ(book.counters().tilesChecked, 1);
    EXPECT_EQ(book.counters().mismatches, 0);
    EXPECT_EQ(book.counters().ownRenders, 0);
}

TEST_F(TileBookTest, WithOneWorkerLeftTheCoordinatorChecks) {
    TileBook& book = MakeBook(2, VerifyAll());
    Join("a", 2);
    board_.Deal();
    board_.TakeOrders();
    Join("b", 0);  // joins and leaves before it takes anything
    ASSERT_TRUE(board_.Answer("a", Key(0, 1)));
    EXPECT_EQ(board_.Accept("a", Key(0, 1)), Verdict::kHold);
    board_.Deal();
    EXPECT_TRUE(board_.TakeOrders().empty()) << "b may still take the check";
    board_.Leave("b");
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{RenderHereOf(0)}));
    EXPECT_TRUE(book.WantsOwnResult(0));
    EXPECT_FALSE(book.WantsOwnResult(1));
    book.Judge(0, true, false);
    EXPECT_FALSE(book.WantsOwnResult(0));
    EXPECT_EQ(book.tilesDone(), 1);
    EXPECT_FALSE(book.Blocked("a"));
    EXPECT_EQ(book.counters().tilesChecked, 1);
    EXPECT_EQ(book.counters().ownRenders, 1);
}

TEST_F(TileBookTest, TheCoordinatorsCheckCatchesTheLoneWorkerLying) {
    TileBook& book = MakeBook(2, VerifyAll());
    Join("a", 2);
    board_.Deal();
    board_.TakeOrders();
    ASSERT_TRUE(board_.Answer("a", Key(0, 1)));
    board_.Accept("a", Key(0, 1));
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{RenderHereOf(0)}));
    ASSERT_TRUE(board_.Answer("a", Key(1, 1)));
    board_.Accept("a", Key(1, 1));  // held too
    book.Judge(0, false, false);
    EXPECT_TRUE(book.Blocked("a"));
    EXPECT_EQ(book.counters().mismatches, 1);
    EXPECT_EQ(book.counters().liars, (std::vector<std::string>{"name-of-a"}));
    // Its other held result is worthless: discarded and dealt again (nobody can take it yet).
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DiscardOf("a", 1)}));
    EXPECT_EQ(book.tilesDone(), 1);
    EXPECT_EQ(book.counters().tilesDiscarded, 1);
    Join("b", 1);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("b", 1, 2)}));
}

// Two workers disagree: the coordinator's own render tells which lied. The liar is blocked,
// every tile it sent (in the image, or held) is discarded and dealt again to honest workers.
TEST_F(TileBookTest, AMismatchIsJudgedByTheCoordinatorAndTheLiarsTilesAreRenderedAgain) {
    TileBookRules rules;
    rules.verifyFraction = 0.5;
    const int tiles = 8;
    TileBook& book = MakeBook(tiles, rules);
    int checked = -1, unchecked = -1;
    for (int i = 0; i < tiles; ++i) (book.Verifies(i) ? checked : unchecked) = i;
    ASSERT_GE(checked, 0);
    ASSERT_GE(unchecked, 0);
    Join("liar", tiles);
    board_.Deal();
    board_.TakeOrders();  // the liar holds every tile
    for (int i = 0; i < tiles; ++i) {
        ASSERT_TRUE(board_.Answer("liar", Key(i, 1)));
        EXPECT_EQ(board_.Accept("liar", Key(i, 1)),
                  book.Verifies(i) ? Verdict::kHold : Verdict::kIntoImage);
    }
    EXPECT_EQ(book.tilesDone(), tiles / 2);
    Join("honest", 1);
    board_.Deal();
    const std::vector<Order> checks = board_.TakeOrders();
    ASSERT_EQ(checks.size(), 1u);
    const int first = checks[0].key.tileIndex;
    EXPECT_TRUE(book.Verifies(first));
    ASSERT_TRUE(board_.Answer("honest", checks[0].key));
    EXPECT_EQ(board_.Accept("honest", checks[0].key), Verdict::kCompare);
    book.Checked(first, false);
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{RenderHereOf(first)}));
    EXPECT_EQ(book.counters().mismatches, 1);
    book.Judge(first, false, true);
    EXPECT_TRUE(book.Blocked("liar"));
    EXPECT_FALSE(book.Blocked("honest"));
    // Every other tile the liar sent: the unchecked ones leave the image, the held ones are
    // dropped; all go back to the queue.
    std::vector<Order> expected;
    for (int i = 0; i < tiles; ++i) {
        if (i != first) expected.push_back(DiscardOf("liar", i));
    }
    EXPECT_EQ(board_.TakeOrders(), expected);
    EXPECT_EQ(book.tilesDone(), 1) << "only the coordinator's own";
    EXPECT_EQ(book.counters().tilesDiscarded, tiles - 1);
    EXPECT_EQ(book.counters().tilesChecked, 1);
    // The honest worker renders them all; the verified ones are checked by the coordinator,
    // the liar being blocked.
    ASSERT_TRUE(board_.Credit("honest", tiles));
    for (int round = 0; round < 2 * tiles && !book.Complete(); ++round) {
        board_.Deal();
        for (const Order& order : board_.TakeOrders()) {
            if (order.kind == Order::Kind::kRenderHere) {
                book.Judge(order.key.tileIndex, true, false);
                continue;
            }
            ASSERT_EQ(order.kind, Order::Kind::kDeal);
            EXPECT_EQ(order.peer, "honest");
            ASSERT_TRUE(board_.Answer("honest", order.key));
            board_.Accept("honest", order.key);
        }
    }
    EXPECT_TRUE(book.Complete());
    EXPECT_EQ(book.counters().liars, (std::vector<std::string>{"name-of-liar"}));
}

TEST_F(TileBookTest, TheCheckerCanLieToo) {
    TileBook& book = MakeBook(2, VerifyAll());
    Join("a", 1);
    Join("b", 0);
    board_.Deal();
    board_.TakeOrders();
    Finish("a", Key(0, 1));  // held
    ASSERT_TRUE(board_.Credit("b", 1));
    board_.Deal();
    // b takes tile 1 (pending tiles wait for checks: a has its credit back, b checks).
    const std::vector<Order> orders = board_.TakeOrders();
    ASSERT_EQ(orders.size(), 2u);
    EXPECT_EQ(orders[0], DealOf("b", 0, 2));
    EXPECT_EQ(orders[1], DealOf("a", 1, 1));
    ASSERT_TRUE(board_.Answer("b", Key(0, 2)));
    EXPECT_EQ(board_.Accept("b", Key(0, 2)), Verdict::kCompare);
    book.Checked(0, false);
    board_.TakeOrders();
    book.Judge(0, true, false);
    EXPECT_TRUE(book.Blocked("b"));
    EXPECT_FALSE(book.Blocked("a"));
    EXPECT_EQ(book.counters().tilesDiscarded, 0) << "b sent nothing that went into the image";
}

TEST_F(TileBookTest, ABackupCopyOnAnotherWorkerIsTheCheck) {
    TileBook& book = MakeBook(1, VerifyAll());
    Join("a", 1);
    Join("b", 1);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 1)}));
    clock_.Advance(3);
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("b", 0, 2)}));  // the backup
    Finish("a", Key(0, 1));
    board_.Deal();
    EXPECT_TRUE(board_.TakeOrders().empty()) << "the backup runs on: no cancel, no new check";
    ASSERT_TRUE(board_.Answer("b", Key(0, 2)));
    EXPECT_EQ(board_.Accept("b", Key(0, 2)), Verdict::kCompare);
    book.Checked(0, true);
    EXPECT_TRUE(book.Complete());
}

TEST_F(TileBookTest, ACheckLostWithItsWorkerIsDealtAgain) {
    TileBook& book = MakeBook(1, VerifyAll());
    Join("a", 1);
    Join("b", 0);
    Join("c", 0);
    board_.Deal();
    board_.TakeOrders();
    Finish("a", Key(0, 1));
    ASSERT_TRUE(board_.Credit("b", 1));
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("b", 0, 2)}));
    board_.Leave("b");
    ASSERT_TRUE(board_.Credit("c", 1));
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DealOf("c", 0, 3)}));
    EXPECT_EQ(book.counters().tilesRequeued, 0) << "the held result stays held";
}

TEST_F(TileBookTest, ALiarThatLeftLosesItsTilesAndStaysBlockedIfItComesBack) {
    TileBook& book = MakeBook(2, VerifyAll());
    Join("liar", 2);
    board_.Deal();
    board_.TakeOrders();
    Finish("liar", Key(0, 1));
    Finish("liar", Key(1, 1));
    board_.Leave("liar");
    board_.Deal();
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{RenderHereOf(0), RenderHereOf(1)}));
    book.Judge(0, false, false);
    EXPECT_EQ(board_.TakeOrders(), (std::vector<Order>{DiscardOf("liar", 1)}));
    EXPECT_FALSE(book.WantsOwnResult(1)) << "its own render of tile 1 is now stale";
    EXPECT_EQ(book.counters().liars, (std::vector<std::string>{"name-of-liar"}));
    Join("liar", 2);
    EXPECT_TRUE(book.Blocked("liar"));
    board_.Deal();
    EXPECT_TRUE(board_.TakeOrders().empty());
}

// Every connection is a new peer: over a long render (a service's job) workers come and go
// without end, and the book remembers only the latest that left.
TEST_F(TileBookTest, OnlyTheLatestDepartedWorkersAreRemembered) {
    TileBook& book = MakeBook(4);
    Join("first", 1);
    book.Block("first", "it sent nonsense");
    board_.Leave("first");
    const int comings = 1000;
    for (int i = 0; i < comings; ++i) {
        const std::string peer = "p" + std::to_string(i);
        Join(peer, 1);
        board_.Deal();
        ASSERT_EQ(board_.TakeOrders().size(), 1u);
        clock_.Advance(1);
        board_.Leave(peer);  // its tile goes back to the queue
        ASSERT_LE(book.DepartedKept(), kDepartedWorkersKept);
    }
    EXPECT_EQ(book.DepartedKept(), kDepartedWorkersKept);
    EXPECT_EQ(book.counters().tilesRequeued, comings);
    // A recent one that was blocked and says hello again on its connection stays blocked...
    Join("late", 1);
    book.Block("late", "it sent nonsense");
    board_.Leave("late");
    Join("late", 1);
    EXPECT_TRUE(book.Blocked("late"));
    // ...the first one is forgotten (a real connection's peer never comes back, so nothing
    // but memory is lost), and the render still finishes.
    Join("first", 4);
    EXPECT_FALSE(book.Blocked("first"));
    board_.Deal();
    for (const Order& order : board_.TakeOrders()) Finish(order.peer, order.key);
    EXPECT_TRUE(book.Complete());
    EXPECT_LE(book.DepartedKept(), kDepartedWorkersKept);
}

}  // namespace
}  // namespace rayfarm::coordinator
