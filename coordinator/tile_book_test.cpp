#include "coordinator/tile_book.h"

#include <gtest/gtest.h>

#include <chrono>

namespace rayfarm::coordinator {

// For gtest's messages; found by argument-dependent lookup, so beside Order's namespace.
void PrintTo(const Order& order, std::ostream* out) {
    const char* kinds[] = {"deal ", "cancel ", "render here ", "discard "};
    *out << kinds[int(order.kind)] << order.peer << " " << farm::Describe(order.key);
}

namespace {

constexpr uint64_t kRender = 0xabc;

// The book's clock, moved by hand: every rule that depends on time is tested tick by tick.
class FakeClock {
public:
    net::Clock::time_point Now() const { return now_; }
    void Advance(double seconds) {
        now_ += std::chrono::duration_cast<net::Clock::duration>(
            std::chrono::duration<double>(seconds));
    }
    TileBook::Now Function() {
        return [this] { return now_; };
    }

private:
    net::Clock::time_point now_ = net::Clock::time_point() + std::chrono::hours(1);
};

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

class TileBookTest : public ::testing::Test {
protected:
    TileBook MakeBook(int tiles, TileBookRules rules = {}) {
        return TileBook(kRender, tiles, rules, clock_.Function());
    }
    // Joins `peer` and grants it `credits`.
    static void Join(TileBook& book, const std::string& peer, int credits) {
        book.Join(peer, "name-of-" + peer);
        ASSERT_TRUE(book.Credit(peer, credits));
    }
    // The worker answers with pixels that go into the image.
    static void Finish(TileBook& book, const std::string& peer, const farm::TileKey& key) {
        ASSERT_TRUE(book.Answer(peer, key));
        book.Accept(peer, key);
    }

    FakeClock clock_;
};

TEST_F(TileBookTest, DealsInTheGivenOrderSkippingDoneTilesAndRequeuedTilesFirst) {
    TileBook book = MakeBook(5);
    book.MarkDone(3);
    book.SetDealOrder({4, 3, 0, 2, 1});
    Join(book, "a", 2);
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("a", 4, 1), DealOf("a", 0, 1)}));
    book.Leave("a");  // its two tiles go back to the front of the queue
    Join(book, "b", 4);
    book.Deal();
    const std::vector<Order> orders = book.TakeOrders();
    ASSERT_EQ(orders.size(), 4u);
    EXPECT_EQ(orders[2], DealOf("b", 2, 1));
    EXPECT_EQ(orders[3], DealOf("b", 1, 1));
}

TEST_F(TileBookTest, DealsToTheWorkerWithMostCreditUntilCreditRunsOut) {
    TileBook book = MakeBook(4);
    Join(book, "a", 2);
    Join(book, "b", 1);
    book.Deal();
    // a (2 credits) first, then a tie at one credit each goes to the first by name.
    EXPECT_EQ(book.TakeOrders(),
              (std::vector<Order>{DealOf("a", 0, 1), DealOf("a", 1, 1), DealOf("b", 2, 1)}));
    EXPECT_EQ(book.InFlight("a"), 2);
    EXPECT_EQ(book.InFlight("b"), 1);
    book.Deal();  // no credit left: nothing more
    EXPECT_TRUE(book.TakeOrders().empty());
    EXPECT_FALSE(book.Complete());
}

TEST_F(TileBookTest, AnAnswerReturnsCreditButNeverMoreThanGranted) {
    TileBook book = MakeBook(3);
    Join(book, "a", 1);
    EXPECT_FALSE(book.Credit("a", -1));
    EXPECT_FALSE(book.Credit("a", kMaxCreditRequest + 1));
    EXPECT_FALSE(book.Credit("stranger", 1));
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 1)}));
    Finish(book, "a", Key(0, 1));
    EXPECT_EQ(book.tilesDone(), 1);
    // A second answer (a duplicate) is fenced and returns no credit beyond the one granted.
    EXPECT_FALSE(book.Answer("a", Key(0, 1)));
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("a", 1, 1)}));
    book.Deal();
    EXPECT_TRUE(book.TakeOrders().empty());
}

TEST_F(TileBookTest, ADeadWorkersTilesGoBackToTheFrontOfTheQueue) {
    TileBook book = MakeBook(4);
    Join(book, "a", 2);
    book.Deal();
    book.TakeOrders();  // a holds tiles 0 and 1
    book.Leave("a");
    EXPECT_EQ(book.counters().tilesRequeued, 2);
    EXPECT_FALSE(book.Knows("a"));
    Join(book, "b", 4);
    book.Deal();
    const std::vector<Order> orders = book.TakeOrders();
    ASSERT_EQ(orders.size(), 4u);
    // The requeued tiles come first, as second attempts.
    EXPECT_EQ(orders[0].key.attempt, 2);
    EXPECT_EQ(orders[1].key.attempt, 2);
    EXPECT_EQ(orders[2], DealOf("b", 2, 1));
    EXPECT_EQ(orders[3], DealOf("b", 3, 1));
}

TEST_F(TileBookTest, LateAndForeignAnswersAreFenced) {
    TileBook book = MakeBook(2);
    Join(book, "a", 1);
    book.Deal();
    book.TakeOrders();
    book.Leave("a");     // declared dead while it rendered tile 0, attempt 1
    Join(book, "a", 1);  // ...and back on a new connection under the same handle
    Join(book, "b", 1);
    book.Deal();
    book.TakeOrders();
    EXPECT_FALSE(book.Answer("a", Key(0, 1)));                         // the old attempt: fenced
    EXPECT_FALSE(book.Answer("a", farm::TileKey{kRender + 1, 0, 2}));  // another render
    EXPECT_FALSE(book.Answer("a", Key(7, 1)));                         // no such tile
    EXPECT_FALSE(book.Answer("a", Key(-1, 1)));
    EXPECT_FALSE(book.Answer("stranger", Key(0, 2)));
    EXPECT_EQ(book.tilesDone(), 0);
}

TEST_F(TileBookTest, AStragglerGetsABackupCopyAndTheFirstResultWins) {
    TileBookRules rules;
    rules.speculateAfterSeconds = 2;
    rules.speculateMedianMultiple = 3;
    TileBook book = MakeBook(2, rules);
    Join(book, "a", 1);
    Join(book, "b", 1);
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 1), DealOf("b", 1, 1)}));
    clock_.Advance(0.5);
    Finish(book, "b", Key(1, 1));  // the median is now 0.5 s: the threshold stays the 2 s floor
    book.Deal();
    EXPECT_TRUE(book.TakeOrders().empty()) << "tile 0 has been out only 0.5 s";
    clock_.Advance(1.4);
    book.Deal();
    EXPECT_TRUE(book.TakeOrders().empty()) << "1.9 s is still under the floor";
    clock_.Advance(0.2);
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("b", 0, 2)}));
    EXPECT_EQ(book.counters().backupCopies, 1);
    Finish(book, "b", Key(0, 2));
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{CancelOf("a", 0, 1)}));
    EXPECT_EQ(book.counters().backupWins, 1);
    EXPECT_TRUE(book.Complete());
    EXPECT_FALSE(book.Answer("a", Key(0, 1))) << "the loser's result is fenced";
}

TEST_F(TileBookTest, NoBackupWhenSpeculationIsOff) {
    TileBookRules rules;
    rules.speculate = false;
    TileBook book = MakeBook(1, rules);
    Join(book, "a", 1);
    Join(book, "b", 1);
    book.Deal();
    book.TakeOrders();
    clock_.Advance(1000);
    book.Deal();
    EXPECT_TRUE(book.TakeOrders().empty());
}

TEST_F(TileBookTest, ACopyPastItsDeadlineIsCancelledAndDealtElsewhere) {
    TileBookRules rules;
    rules.tileTimeoutSeconds = 10;
    rules.speculate = false;
    TileBook book = MakeBook(1, rules);
    Join(book, "a", 2);
    Join(book, "b", 1);
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 1)}));
    clock_.Advance(10);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_TRUE(book.TakeOrders().empty()) << "exactly at the deadline is not past it";
    clock_.Advance(0.5);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{CancelOf("a", 0, 1)}));
    EXPECT_EQ(book.counters().tilesTimedOut, 1);
    EXPECT_EQ(book.counters().tileFailures, 1);
    // a comes first among equals, but the tile just failed on a: b gets it.
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("b", 0, 2)}));
}

TEST_F(TileBookTest, AWorkerThatKeepsFailingIsBlocked) {
    TileBookRules rules;
    rules.maxTileAttempts = 2;
    TileBook book = MakeBook(4, rules);
    Join(book, "a", 2);
    Join(book, "b", 1);
    book.Deal();
    book.TakeOrders();  // a: tiles 0, 1; b: tile 2
    ASSERT_TRUE(book.Answer("a", Key(0, 1)));
    ASSERT_TRUE(book.Fail("a", Key(0, 1), "boom").ok());
    EXPECT_FALSE(book.Blocked("a"));
    ASSERT_TRUE(book.Answer("a", Key(1, 1)));
    ASSERT_TRUE(book.Fail("a", Key(1, 1), "boom").ok());
    EXPECT_TRUE(book.Blocked("a"));
    EXPECT_EQ(book.UsableWorkers(), 1);
    ASSERT_TRUE(book.Credit("b", 3));
    book.Deal();  // a has its two credits back, but gets nothing
    EXPECT_EQ(book.TakeOrders(),
              (std::vector<Order>{DealOf("b", 1, 2), DealOf("b", 0, 2), DealOf("b", 3, 1)}));
}

TEST_F(TileBookTest, ATileThatFailsTooOftenFailsTheRender) {
    TileBookRules rules;
    rules.maxTileAttempts = 2;
    TileBook book = MakeBook(1, rules);
    Join(book, "a", 1);
    Join(book, "b", 1);
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 1)}));
    ASSERT_TRUE(book.Answer("a", Key(0, 1)));
    ASSERT_TRUE(book.Fail("a", Key(0, 1), "first").ok());
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("b", 0, 2)}));
    ASSERT_TRUE(book.Answer("b", Key(0, 2)));
    Status status = book.Fail("b", Key(0, 2), "second");
    ASSERT_FALSE(status.ok());
    EXPECT_NE(status.message().find("tile 0 failed 2 times"), std::string::npos)
        << status.message();
    EXPECT_NE(status.message().find("name-of-b: second"), std::string::npos) << status.message();
}

TEST_F(TileBookTest, AFailedTileGoesBackToItsWorkerWhenNoOtherIsLeft) {
    TileBook book = MakeBook(1);
    Join(book, "a", 1);
    book.Deal();
    book.TakeOrders();
    ASSERT_TRUE(book.Answer("a", Key(0, 1)));
    ASSERT_TRUE(book.Fail("a", Key(0, 1), "flaky").ok());
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 2)}));
}

TEST_F(TileBookTest, WhileABackupRunsAFailedCopyIsNotRequeued) {
    TileBookRules rules;
    rules.speculateAfterSeconds = 1;
    TileBook book = MakeBook(1, rules);
    Join(book, "a", 1);
    Join(book, "b", 1);
    book.Deal();
    book.TakeOrders();
    clock_.Advance(1);
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("b", 0, 2)}));
    ASSERT_TRUE(book.Answer("a", Key(0, 1)));
    ASSERT_TRUE(book.Fail("a", Key(0, 1), "boom").ok());
    EXPECT_EQ(book.counters().tilesRequeued, 0) << "the backup copy is the retry";
    Finish(book, "b", Key(0, 2));
    EXPECT_TRUE(book.Complete());
}

TEST_F(TileBookTest, ABadResultBlocksItsWorkerAndItsTilesGoElsewhere) {
    TileBook book = MakeBook(4);
    Join(book, "a", 2);
    Join(book, "b", 1);
    book.Deal();
    book.TakeOrders();  // a: tiles 0, 1; b: tile 2
    ASSERT_TRUE(book.Answer("a", Key(0, 1)));
    book.Reject("a", Key(0, 1), "pixel 3 is (nan, 0, 0)");
    EXPECT_TRUE(book.Blocked("a"));
    EXPECT_EQ(book.InFlight("a"), 0) << "every copy of a blocked worker is void";
    EXPECT_EQ(book.counters().resultsRejected, 1);
    EXPECT_EQ(book.counters().tileFailures, 0) << "the tile is not at fault";
    EXPECT_FALSE(book.Answer("a", Key(1, 1))) << "its other copy is fenced";
    ASSERT_TRUE(book.Credit("a", 4));
    ASSERT_TRUE(book.Credit("b", 3));
    book.Deal();  // a gets nothing more; tiles 0 and 1 go to b first, as second attempts
    EXPECT_EQ(book.TakeOrders(),
              (std::vector<Order>{DealOf("b", 1, 2), DealOf("b", 0, 2), DealOf("b", 3, 1)}));
}

TEST_F(TileBookTest, FencedAnswersEarnNoCredit) {
    TileBook book = MakeBook(3);
    Join(book, "a", 1);
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 1)}));
    // Answers to copies the book never dealt a: another render, another tile, a replay.
    EXPECT_FALSE(book.Answer("a", farm::TileKey{kRender + 1, 0, 1}));
    EXPECT_FALSE(book.Answer("a", Key(1, 1)));
    EXPECT_FALSE(book.Answer("a", Key(0, 7)));
    book.Deal();
    EXPECT_TRUE(book.TakeOrders().empty()) << "no credit came back";
    Finish(book, "a", Key(0, 1));
    EXPECT_FALSE(book.Answer("a", Key(0, 1)));  // the same result again
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("a", 1, 1)}));
    book.Deal();
    EXPECT_TRUE(book.TakeOrders().empty()) << "one credit, however often it answers";
}

TEST_F(TileBookTest, TheAnswerToACancelledCopyReturnsItsCreditOnce) {
    TileBookRules rules;
    rules.speculateAfterSeconds = 1;
    TileBook book = MakeBook(2, rules);
    Join(book, "a", 1);
    Join(book, "b", 1);
    book.Deal();
    book.TakeOrders();  // a: tile 0; b: tile 1
    Finish(book, "b", Key(1, 1));
    clock_.Advance(1);
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("b", 0, 2)}));
    Finish(book, "b", Key(0, 2));
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{CancelOf("a", 0, 1)}));
    EXPECT_EQ(book.Credits("a"), 0);
    EXPECT_FALSE(book.Answer("a", Key(0, 1)));  // its TileFailed{cancelled}: fenced, but owed
    EXPECT_EQ(book.Credits("a"), 1);
    ASSERT_TRUE(book.Credit("a", 1));
    EXPECT_EQ(book.Credits("a"), 2);
    EXPECT_FALSE(book.Answer("a", Key(0, 1)));  // a replay is owed nothing
    EXPECT_EQ(book.Credits("a"), 2);
}

TEST_F(TileBookTest, CreditIsCappedPerWorker) {
    TileBook book = MakeBook(2 * kMaxWorkerCredits + 10);
    Join(book, "greedy", kMaxCreditRequest);
    ASSERT_TRUE(book.Credit("greedy", kMaxCreditRequest));  // asking twice gets no more
    Join(book, "honest", 2);
    book.Deal();
    const std::vector<Order> orders = book.TakeOrders();
    EXPECT_EQ(book.InFlight("greedy"), kMaxWorkerCredits);
    EXPECT_EQ(book.InFlight("honest"), 2);
    EXPECT_EQ(orders.size(), size_t(kMaxWorkerCredits + 2));
    EXPECT_EQ(book.Credits("greedy"), 0);
    // Answering returns credit up to the cap, never past it.
    for (int tile = 0; tile < 5; ++tile) Finish(book, "greedy", Key(tile, 1));
    EXPECT_EQ(book.Credits("greedy"), 5);
    ASSERT_TRUE(book.Credit("greedy", kMaxCreditRequest));
    EXPECT_EQ(book.Credits("greedy") + book.InFlight("greedy"), kMaxWorkerCredits);
}

TEST_F(TileBookTest, OneWorkersFailuresNeverFailTheRender) {
    TileBookRules rules;
    rules.maxTileAttempts = 3;
    TileBook book = MakeBook(1, rules);
    Join(book, "liar", 1);
    for (int attempt = 1; attempt <= 3; ++attempt) {
        book.Deal();
        ASSERT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("liar", 0, attempt)}));
        ASSERT_TRUE(book.Answer("liar", Key(0, attempt)));
        EXPECT_TRUE(book.Fail("liar", Key(0, attempt), "forged").ok())
            << "one peer's word, however often said, is not independent agreement";
    }
    EXPECT_TRUE(book.Blocked("liar")) << "its claims count against it";
    Join(book, "honest", 1);
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("honest", 0, 4)}));
}

TEST_F(TileBookTest, AHoarderLosesItsTilesAtTheDefaultDeadline) {
    TileBookRules rules;
    rules.speculate = false;  // the deadline alone
    TileBook book = MakeBook(2, rules);
    Join(book, "hoarder", 1);
    Join(book, "honest", 1);
    book.Deal();
    EXPECT_EQ(book.TakeOrders(),
              (std::vector<Order>{DealOf("hoarder", 0, 1), DealOf("honest", 1, 1)}));
    clock_.Advance(1);
    Finish(book, "honest", Key(1, 1));  // the median is 1 s: the deadline is the 60 s floor
    clock_.Advance(59);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_TRUE(book.TakeOrders().empty()) << "60 s is not past the deadline";
    clock_.Advance(0.5);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{CancelOf("hoarder", 0, 1)}));
    EXPECT_EQ(book.counters().tilesTimedOut, 1);
    EXPECT_EQ(book.counters().tileFailures, 0) << "a slow or hoarded tile is not broken";
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("honest", 0, 2)}));
}

TEST_F(TileBookTest, TheDefaultDeadlineFollowsTheMedianAndDoublesPerExpiry) {
    TileBookRules rules;
    rules.speculate = false;
    TileBook book = MakeBook(2, rules);
    Join(book, "a", 1);
    Join(book, "b", 1);
    book.Deal();
    book.TakeOrders();  // a: tile 0; b: tile 1
    clock_.Advance(10);
    Finish(book, "a", Key(0, 1));  // median 10 s: the deadline is 20 x 10 = 200 s
    clock_.Advance(190);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_TRUE(book.TakeOrders().empty()) << "b's copy is 200 s old: not past";
    clock_.Advance(1);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{CancelOf("b", 1, 1)}));
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("a", 1, 2)}));
    // The tile expired once: its next copy has twice as long, so an honestly heavy tile ends.
    clock_.Advance(399);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_TRUE(book.TakeOrders().empty());
    Finish(book, "a", Key(1, 2));
    EXPECT_TRUE(book.Complete());
}

TEST_F(TileBookTest, BeforeAnyTileIsDoneTheFloorAppliesAndCountsAgainstNobody) {
    TileBookRules rules;
    rules.speculate = false;
    rules.maxTileAttempts = 1;
    TileBook book = MakeBook(1, rules);
    Join(book, "a", 1);
    book.Deal();
    book.TakeOrders();
    clock_.Advance(kDefaultDeadlineFloorSeconds + 1);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{CancelOf("a", 0, 1)}));
    EXPECT_FALSE(book.Blocked("a")) << "no pace to measure it by: the render may just be heavy";
    EXPECT_FALSE(book.Answer("a", Key(0, 1)));  // it answers the cancel: its credit comes back
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 2)}));
}

TEST_F(TileBookTest, AHoarderIsBlockedOnceTheFarmHasAPace) {
    TileBookRules rules;
    rules.speculate = false;
    rules.maxTileAttempts = 2;
    TileBook book = MakeBook(4, rules);
    Join(book, "honest", 1);
    Join(book, "hoarder", 2);
    book.Deal();
    EXPECT_EQ(book.TakeOrders(),
              (std::vector<Order>{DealOf("hoarder", 0, 1), DealOf("hoarder", 1, 1),
                                  DealOf("honest", 2, 1)}));
    clock_.Advance(1);
    Finish(book, "honest", Key(2, 1));
    clock_.Advance(kDefaultDeadlineFloorSeconds);
    ASSERT_TRUE(book.ExpireDeadlines().ok());
    EXPECT_TRUE(book.Blocked("hoarder")) << "two expiries, measured against a 1 s median";
    book.Deal();  // requeued tiles first
    EXPECT_EQ(book.TakeOrders(),
              (std::vector<Order>{CancelOf("hoarder", 0, 1), CancelOf("hoarder", 1, 1),
                                  DealOf("honest", 1, 2)}));
}

TEST_F(TileBookTest, ReadyWorkersCountsThoseGrantedCredit) {
    TileBook book = MakeBook(1);
    book.Join("a", "w1");
    book.Join("b", "w2");
    EXPECT_EQ(book.ReadyWorkers(), 0);
    EXPECT_EQ(book.UsableWorkers(), 2);
    ASSERT_TRUE(book.Credit("a", 2));
    EXPECT_EQ(book.ReadyWorkers(), 1);
}

}  // namespace
}  // namespace rayfarm::coordinator

namespace rayfarm::coordinator {
namespace {

TEST_F(TileBookTest, TilesMarkedDoneFromAJournalAreNeverDealt) {
    TileBook book = MakeBook(4);
    book.MarkDone(0);
    book.MarkDone(2);
    EXPECT_EQ(book.tilesDone(), 2);
    Join(book, "a", 4);
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("a", 1, 1), DealOf("a", 3, 1)}));
    Finish(book, "a", Key(1, 1));
    Finish(book, "a", Key(3, 1));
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
    TileBook book = MakeBook(2);
    Join(book, "a", 2);
    book.Deal();
    book.TakeOrders();
    ASSERT_TRUE(book.Answer("a", Key(0, 1)));
    EXPECT_EQ(book.Accept("a", Key(0, 1)), Verdict::kIntoImage);
    EXPECT_FALSE(book.Verifies(0));
    EXPECT_EQ(book.tilesDone(), 1);
}

TEST_F(TileBookTest, AVerifiedTileIsHeldUntilAnotherWorkerAgrees) {
    TileBook book = MakeBook(1, VerifyAll());
    Join(book, "a", 1);
    Join(book, "b", 0);
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 1)}));
    ASSERT_TRUE(book.Answer("a", Key(0, 1)));
    EXPECT_EQ(book.Accept("a", Key(0, 1)), Verdict::kHold);
    EXPECT_EQ(book.tilesDone(), 0) << "held, not in the image";
    book.Deal();
    // a has credit again, but a check must be another worker's: it waits for b.
    EXPECT_TRUE(book.TakeOrders().empty());
    ASSERT_TRUE(book.Credit("b", 1));
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("b", 0, 2)}));
    ASSERT_TRUE(book.Answer("b", Key(0, 2)));
    EXPECT_EQ(book.Accept("b", Key(0, 2)), Verdict::kCompare);
    book.Checked(0, true);
    EXPECT_TRUE(book.Complete());
    EXPECT_EQ(book.counters().tilesChecked, 1);
    EXPECT_EQ(book.counters().mismatches, 0);
    EXPECT_EQ(book.counters().ownRenders, 0);
}

TEST_F(TileBookTest, WithOneWorkerLeftTheCoordinatorChecks) {
    TileBook book = MakeBook(2, VerifyAll());
    Join(book, "a", 2);
    book.Deal();
    book.TakeOrders();
    Join(book, "b", 0);  // joins and leaves before it takes anything
    ASSERT_TRUE(book.Answer("a", Key(0, 1)));
    EXPECT_EQ(book.Accept("a", Key(0, 1)), Verdict::kHold);
    book.Deal();
    EXPECT_TRUE(book.TakeOrders().empty()) << "b may still take the check";
    book.Leave("b");
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{RenderHereOf(0)}));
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
    TileBook book = MakeBook(2, VerifyAll());
    Join(book, "a", 2);
    book.Deal();
    book.TakeOrders();
    ASSERT_TRUE(book.Answer("a", Key(0, 1)));
    book.Accept("a", Key(0, 1));
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{RenderHereOf(0)}));
    ASSERT_TRUE(book.Answer("a", Key(1, 1)));
    book.Accept("a", Key(1, 1));  // held too
    book.Judge(0, false, false);
    EXPECT_TRUE(book.Blocked("a"));
    EXPECT_EQ(book.counters().mismatches, 1);
    EXPECT_EQ(book.counters().liars, (std::vector<std::string>{"name-of-a"}));
    // Its other held result is worthless: discarded and dealt again (nobody can take it yet).
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DiscardOf("a", 1)}));
    EXPECT_EQ(book.tilesDone(), 1);
    EXPECT_EQ(book.counters().tilesDiscarded, 1);
    Join(book, "b", 1);
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("b", 1, 2)}));
}

// Two workers disagree: the coordinator's own render tells which lied. The liar is blocked,
// every tile it sent (in the image, or held) is discarded and dealt again to honest workers.
TEST_F(TileBookTest, AMismatchIsJudgedByTheCoordinatorAndTheLiarsTilesAreRenderedAgain) {
    TileBookRules rules;
    rules.verifyFraction = 0.5;
    const int tiles = 8;
    TileBook book = MakeBook(tiles, rules);
    int checked = -1, unchecked = -1;
    for (int i = 0; i < tiles; ++i) (book.Verifies(i) ? checked : unchecked) = i;
    ASSERT_GE(checked, 0);
    ASSERT_GE(unchecked, 0);
    Join(book, "liar", tiles);
    book.Deal();
    book.TakeOrders();  // the liar holds every tile
    for (int i = 0; i < tiles; ++i) {
        ASSERT_TRUE(book.Answer("liar", Key(i, 1)));
        EXPECT_EQ(book.Accept("liar", Key(i, 1)),
                  book.Verifies(i) ? Verdict::kHold : Verdict::kIntoImage);
    }
    EXPECT_EQ(book.tilesDone(), tiles / 2);
    Join(book, "honest", 1);
    book.Deal();
    const std::vector<Order> checks = book.TakeOrders();
    ASSERT_EQ(checks.size(), 1u);
    const int first = checks[0].key.tileIndex;
    EXPECT_TRUE(book.Verifies(first));
    ASSERT_TRUE(book.Answer("honest", checks[0].key));
    EXPECT_EQ(book.Accept("honest", checks[0].key), Verdict::kCompare);
    book.Checked(first, false);
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{RenderHereOf(first)}));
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
    EXPECT_EQ(book.TakeOrders(), expected);
    EXPECT_EQ(book.tilesDone(), 1) << "only the coordinator's own";
    EXPECT_EQ(book.counters().tilesDiscarded, tiles - 1);
    EXPECT_EQ(book.counters().tilesChecked, 1);
    // The honest worker renders them all; the verified ones are checked by the coordinator,
    // the liar being blocked.
    ASSERT_TRUE(book.Credit("honest", tiles));
    for (int round = 0; round < 2 * tiles && !book.Complete(); ++round) {
        book.Deal();
        for (const Order& order : book.TakeOrders()) {
            if (order.kind == Order::Kind::kRenderHere) {
                book.Judge(order.key.tileIndex, true, false);
                continue;
            }
            ASSERT_EQ(order.kind, Order::Kind::kDeal);
            EXPECT_EQ(order.peer, "honest");
            ASSERT_TRUE(book.Answer("honest", order.key));
            book.Accept("honest", order.key);
        }
    }
    EXPECT_TRUE(book.Complete());
    EXPECT_EQ(book.counters().liars, (std::vector<std::string>{"name-of-liar"}));
}

TEST_F(TileBookTest, TheCheckerCanLieToo) {
    TileBook book = MakeBook(2, VerifyAll());
    Join(book, "a", 1);
    Join(book, "b", 0);
    book.Deal();
    book.TakeOrders();
    Finish(book, "a", Key(0, 1));  // held
    ASSERT_TRUE(book.Credit("b", 1));
    book.Deal();
    // b takes tile 1 (pending tiles wait for checks: a has its credit back, b checks).
    const std::vector<Order> orders = book.TakeOrders();
    ASSERT_EQ(orders.size(), 2u);
    EXPECT_EQ(orders[0], DealOf("b", 0, 2));
    EXPECT_EQ(orders[1], DealOf("a", 1, 1));
    ASSERT_TRUE(book.Answer("b", Key(0, 2)));
    EXPECT_EQ(book.Accept("b", Key(0, 2)), Verdict::kCompare);
    book.Checked(0, false);
    book.TakeOrders();
    book.Judge(0, true, false);
    EXPECT_TRUE(book.Blocked("b"));
    EXPECT_FALSE(book.Blocked("a"));
    EXPECT_EQ(book.counters().tilesDiscarded, 0) << "b sent nothing that went into the image";
}

TEST_F(TileBookTest, ABackupCopyOnAnotherWorkerIsTheCheck) {
    TileBook book = MakeBook(1, VerifyAll());
    Join(book, "a", 1);
    Join(book, "b", 1);
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("a", 0, 1)}));
    clock_.Advance(3);
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("b", 0, 2)}));  // the backup
    Finish(book, "a", Key(0, 1));
    book.Deal();
    EXPECT_TRUE(book.TakeOrders().empty()) << "the backup runs on: no cancel, no new check";
    ASSERT_TRUE(book.Answer("b", Key(0, 2)));
    EXPECT_EQ(book.Accept("b", Key(0, 2)), Verdict::kCompare);
    book.Checked(0, true);
    EXPECT_TRUE(book.Complete());
}

TEST_F(TileBookTest, ACheckLostWithItsWorkerIsDealtAgain) {
    TileBook book = MakeBook(1, VerifyAll());
    Join(book, "a", 1);
    Join(book, "b", 0);
    Join(book, "c", 0);
    book.Deal();
    book.TakeOrders();
    Finish(book, "a", Key(0, 1));
    ASSERT_TRUE(book.Credit("b", 1));
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("b", 0, 2)}));
    book.Leave("b");
    ASSERT_TRUE(book.Credit("c", 1));
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DealOf("c", 0, 3)}));
    EXPECT_EQ(book.counters().tilesRequeued, 0) << "the held result stays held";
}

TEST_F(TileBookTest, ALiarThatLeftLosesItsTilesAndStaysBlockedIfItComesBack) {
    TileBook book = MakeBook(2, VerifyAll());
    Join(book, "liar", 2);
    book.Deal();
    book.TakeOrders();
    Finish(book, "liar", Key(0, 1));
    Finish(book, "liar", Key(1, 1));
    book.Leave("liar");
    book.Deal();
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{RenderHereOf(0), RenderHereOf(1)}));
    book.Judge(0, false, false);
    EXPECT_EQ(book.TakeOrders(), (std::vector<Order>{DiscardOf("liar", 1)}));
    EXPECT_FALSE(book.WantsOwnResult(1)) << "its own render of tile 1 is now stale";
    EXPECT_EQ(book.counters().liars, (std::vector<std::string>{"name-of-liar"}));
    Join(book, "liar", 2);
    EXPECT_TRUE(book.Blocked("liar"));
    book.Deal();
    EXPECT_TRUE(book.TakeOrders().empty());
}

}  // namespace
}  // namespace rayfarm::coordinator
