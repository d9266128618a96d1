#include "common/util/wakeup.h"

#include <gtest/gtest.h>
#include <poll.h>

#include <atomic>
#include <thread>

namespace rayfarm::util {
namespace {

// Whether the loop's poll would return at once.
bool Readable(const Wakeup& wakeup) {
    pollfd item{wakeup.fd(), POLLIN, 0};
    return ::poll(&item, 1, 0) == 1 && (item.revents & POLLIN) != 0;
}

TEST(WakeupTest, ARaiseWakesThePollOnceAndTakeQuietsIt) {
    Expected<Wakeup> wakeup = Wakeup::Create();
    ASSERT_TRUE(wakeup.ok()) << wakeup.status().message();
    EXPECT_FALSE(Readable(*wakeup));
    EXPECT_FALSE(wakeup->Take());
    wakeup->Raise();
    wakeup->Raise();
    EXPECT_TRUE(Readable(*wakeup));
    EXPECT_TRUE(wakeup->Take());  // both raises, taken as one
    EXPECT_FALSE(Readable(*wakeup));
    EXPECT_FALSE(wakeup->Take());
}

TEST(WakeupTest, RaisesBeyondWhatThePipeHoldsNeitherBlockNorGetLost) {
    Expected<Wakeup> wakeup = Wakeup::Create();
    ASSERT_TRUE(wakeup.ok());
    for (int i = 0; i < 200000; ++i) wakeup->Raise();  // a pipe holds 64 KiB on Linux
    EXPECT_TRUE(Readable(*wakeup));
    EXPECT_TRUE(wakeup->Take());
    EXPECT_FALSE(Readable(*wakeup));
}

TEST(WakeupTest, EveryRaiseFromAnotherThreadWakesTheLoopsPoll) {
    Expected<Wakeup> wakeup = Wakeup::Create();
    ASSERT_TRUE(wakeup.ok());
    constexpr int kRounds = 500;
    std::atomic<int> taken{0};
    // The other thread raises, then waits until the loop has taken that raise, and again: a
    // raise lost between a poll and a take would leave the loop asleep (its poll's bound
    // below, 10 s, fails the test instead of hanging it).
    std::thread raiser([&] {
        for (int round = 0; round < kRounds; ++round) {
            wakeup->Raise();
            while (taken.load() == round) std::this_thread::yield();
        }
    });
    int woken = 0;
    while (taken.load() < kRounds) {
        pollfd item{wakeup->fd(), POLLIN, 0};
        if (::poll(&item, 1, 10000) != 1) break;
        if (wakeup->Take()) {
            ++woken;
            ++taken;
        }
    }
    if (taken.load() < kRounds) taken = kRounds;  // frees the raiser when a wake was lost
    raiser.join();
    EXPECT_EQ(woken, kRounds);
}

TEST(WakeupTest, AMovedWakeupKeepsItsPipe) {
    Expected<Wakeup> made = Wakeup::Create();
    ASSERT_TRUE(made.ok());
    Wakeup wakeup = std::move(*made);
    wakeup.Raise();
    EXPECT_TRUE(Readable(wakeup));
    EXPECT_TRUE(wakeup.Take());
}

}  // namespace
}  // namespace rayfarm::util
