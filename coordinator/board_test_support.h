#pragma once

#include <chrono>
#include <ostream>

#include <gtest/gtest.h>

#include <string>

#include "coordinator/job_board.h"
#include "coordinator/tile_book.h"

// What the tests of the TileBook and the JobBoard share: a clock moved by hand and a way to
// print orders. For tests only.

namespace rayfarm::coordinator {

// For gtest's messages; found by argument-dependent lookup, so beside Order's namespace.
inline void PrintTo(const Order& order, std::ostream* out) {
    const char* kinds[] = {"deal ", "cancel ", "render here ", "discard "};
    *out << kinds[int(order.kind)] << order.peer << " " << farm::Describe(order.key);
}

// The board's clock, moved by hand: every rule that depends on time is tested tick by tick.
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

// Joins `peer` to the board and grants it `credits`.
inline void JoinWithCredit(JobBoard& board, const std::string& peer, int credits) {
    board.Join(peer, "name-of-" + peer);
    ASSERT_TRUE(board.Credit(peer, credits));
}

// The worker answers the copy `key` with pixels that go into the image.
inline void FinishCopy(JobBoard& board, const std::string& peer, const farm::TileKey& key) {
    ASSERT_TRUE(board.Answer(peer, key));
    board.Accept(peer, key);
}

}  // namespace rayfarm::coordinator
