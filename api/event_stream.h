#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "service/farm_status.h"

namespace rayfarm::api {

// GET /api/events as Server-Sent Events (the WHATWG EventSource format): each FarmEvent as
//   id: SEQUENCE / event: job|tile|worker / data: {EventToJson} / (blank line)
// a "resync" event when events the reader asked for were dropped before it came (it must read
// the jobs again), and a comment line as a keep-alive, which also finds readers that left.

inline constexpr int kKeepAliveSeconds = 15;

std::string FormatEvent(const service::FarmEvent& event);
// `after` is the number the reader asked to continue from.
std::string FormatResync(uint64_t after);
inline constexpr std::string_view kKeepAliveComment = ": keep-alive\n\n";

// A Last-Event-ID header or ?after= value: a decimal event number; none for anything else.
std::optional<uint64_t> ParseEventNumber(std::string_view text);

// One reader's stream: what it has been sent, and the next piece of it. `write` sends bytes
// and returns false once the reader is gone.
class EventStream {
public:
    EventStream(const service::FarmStatusBoard& board, uint64_t after);

    // Waits up to `wait` for events and writes them (or a keep-alive when due). False when the
    // stream is over: the reader left, or the board closed.
    bool WriteNext(const std::function<bool(std::string_view)>& write,
                   std::chrono::milliseconds wait);

private:
    const service::FarmStatusBoard& board_;
    uint64_t after_;
    std::chrono::steady_clock::time_point lastWrite_;
};

// At most `limit` streams open at once: each holds one of the server's threads.
class StreamSlots {
public:
    explicit StreamSlots(int limit) : limit_(limit) {}
    bool TryTake();
    void Give();
    int open() const { return open_.load(); }

private:
    const int limit_;
    std::atomic<int> open_{0};
};

}  // namespace rayfarm::api
