#include "service/farm_status.h"

#include <algorithm>
#include <utility>

namespace rayfarm::service {

FarmStatusBoard::FarmStatusBoard(size_t keptEvents)
    : keptEvents_(std::max<size_t>(keptEvents, 1)) {}

void FarmStatusBoard::Publish(FarmStatus status) {
    std::lock_guard lock(mutex_);
    status_ = std::move(status);
}

FarmStatus FarmStatusBoard::Latest() const {
    std::lock_guard lock(mutex_);
    return status_;
}

void FarmStatusBoard::Emit(FarmEvent event) {
    {
        std::lock_guard lock(mutex_);
        event.sequence = ++lastSequence_;
        events_.push_back(std::move(event));
        while (events_.size() > keptEvents_) events_.pop_front();
    }
    changed_.notify_all();
}

EventBatch FarmStatusBoard::EventsAfter(uint64_t after, size_t limit,
                                        std::chrono::milliseconds wait) const {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, wait, [&] { return closed_ || lastSequence_ > after; });
    EventBatch batch;
    batch.closed = closed_;
    if (events_.empty()) return batch;
    // Sequences are consecutive, so the first wanted event's place is arithmetic.
    const uint64_t oldest = events_.front().sequence;
    batch.missed = after + 1 < oldest && after != 0;
    const uint64_t from = std::max(after + 1, oldest);
    for (uint64_t s = from; s <= lastSequence_ && batch.events.size() < limit; ++s) {
        batch.events.push_back(events_[s - oldest]);
    }
    return batch;
}

uint64_t FarmStatusBoard::LastSequence() const {
    std::lock_guard lock(mutex_);
    return lastSequence_;
}

void FarmStatusBoard::Close() {
    {
        std::lock_guard lock(mutex_);
        closed_ = true;
    }
    changed_.notify_all();
}

void FarmStatusBoard::Tick(Clock::time_point now) {
    lastTick_.store(now.time_since_epoch().count(), std::memory_order_relaxed);
}

std::optional<FarmStatusBoard::Clock::time_point> FarmStatusBoard::LastTick() const {
    const Clock::rep ticks = lastTick_.load(std::memory_order_relaxed);
    if (ticks == kNeverTicked) return std::nullopt;
    return Clock::time_point(Clock::duration(ticks));
}

}  // namespace rayfarm::service
