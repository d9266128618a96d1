#pragma once

#include <chrono>
#include <cstdint>

namespace rayfarm::util {

// At most `linesPerSecond` log lines of one kind a second, so a peer that floods the farm with
// junk cannot flood its log (or its disk) too; the lines held back are counted and named by the
// next line let through. Not thread-safe: one per loop.
class LineBudget {
public:
    using Clock = std::chrono::steady_clock;

    explicit LineBudget(int linesPerSecond) : linesPerSecond_(linesPerSecond) {}

    // True when a line may be written at `now`; *heldBack then says how many were not since the
    // last one written (say so in the line when it is not 0).
    bool Allow(Clock::time_point now, uint64_t* heldBack) {
        if (now - windowStart_ >= std::chrono::seconds(1)) {
            windowStart_ = now;
            linesInWindow_ = 0;
        }
        if (linesInWindow_ >= linesPerSecond_) {
            ++heldBack_;
            ++totalHeldBack_;
            return false;
        }
        ++linesInWindow_;
        *heldBack = heldBack_;
        heldBack_ = 0;
        return true;
    }
    uint64_t totalHeldBack() const { return totalHeldBack_; }

private:
    int linesPerSecond_;
    Clock::time_point windowStart_{};
    int linesInWindow_ = 0;
    uint64_t heldBack_ = 0;
    uint64_t totalHeldBack_ = 0;
};

}  // namespace rayfarm::util
