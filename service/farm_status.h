#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "service/job_store.h"

namespace rayfarm::service {

// What the farm looks like now, as the service's loop last saw it: the live half of what the
// HTTP API and the dashboard show (the durable half, jobs and their tiles, is the JobStore's).
// The loop publishes a whole FarmStatus a few times a second; readers copy the latest.

struct WorkerStatus {
    std::string id;       // the name the log uses: "w3", or "alice/w3" under CURVE
    std::string keyName;  // the CURVE key's NAME it was admitted with; empty without CURVE
    std::string host;
    int pid = 0;
    int threads = 0;
    // "working" (holds a copy), "idle", and for the ones kept after they went: "left",
    // "dead", "revoked", "blocked"; "refused" for a connection turned away at hello.
    std::string state;
    std::string reason;         // why it is blocked, revoked or refused; empty otherwise
    std::optional<JobId> job;   // the job of the copy it got last, while it is working
    int64_t tiles = 0;          // results of it accepted, every job
    double tilesPerSecond = 0;  // accepted tiles over the time it has been connected
    double raysPerSecond = 0;   // rays of its accepted tiles over the same time
    double secondsSinceHeard = 0;
    bool operator==(const WorkerStatus&) const = default;
};

// A job the loop has on its board (queued, running or paused).
struct JobActivity {
    JobId id = 0;
    int workers = 0;  // workers holding a copy of it now
    double tilesPerSecond = 0;
    double raysPerSecond = 0;
    double elapsedSeconds = 0;         // since its first tile was dealt (this run of the service)
    std::optional<double> etaSeconds;  // at the recent pace; none before there is one
    std::map<std::string, int64_t> tilesByWorker;  // accepted tiles by worker id
    bool operator==(const JobActivity&) const = default;
};

struct FarmStatus {
    std::vector<WorkerStatus> workers;  // connected ones, then the latest ones kept after
    std::vector<JobActivity> jobs;      // by job id
    int workersAlive = 0;
    double tilesPerSecond = 0;  // the whole farm, recent pace
    double raysPerSecond = 0;
    int64_t tilesAccepted = 0;   // since the service started
    uint64_t bytesReceived = 0;  // message payload bytes from workers
    uint64_t bytesSent = 0;
    double uptimeSeconds = 0;
    bool operator==(const FarmStatus&) const = default;
};

// One thing that happened, for `GET /api/events`. Numbered from 1 in the order they were
// emitted, so a reader that asks for what came after its last number misses nothing that is
// still kept.
struct FarmEvent {
    uint64_t sequence = 0;
    // "job" (a job was created or changed state or priority), "tile" (a tile of `job` was
    // accepted), "worker" (one joined, left, died or was blocked).
    std::string kind;
    std::optional<JobId> job;
    std::string worker;  // the worker's id, for "worker" and "tile"
    std::string detail;  // the new state, "priority 5", the tile index...
    bool operator==(const FarmEvent&) const = default;
};

// What EventsAfter found.
struct EventBatch {
    std::vector<FarmEvent> events;
    // True when events after the asked number were dropped before the reader came for them:
    // the reader must read the state again (GET /api/jobs) rather than trust its own.
    bool missed = false;
    bool closed = false;  // the board was closed: the service is stopping
};

// The latest FarmStatus and the recent events, shared between the loop (the writer) and the
// HTTP threads (readers). Every member is thread-safe. Bounded: at most `keptEvents` events are
// kept (the oldest go first), so a reader that never comes back costs nothing.
class FarmStatusBoard {
public:
    static constexpr size_t kDefaultKeptEvents = 4096;
    explicit FarmStatusBoard(size_t keptEvents = kDefaultKeptEvents);

    void Publish(FarmStatus status);
    FarmStatus Latest() const;

    // Appends an event (its sequence is set here) and wakes the readers waiting for one.
    void Emit(FarmEvent event);
    // The events numbered above `after`, at most `limit` of them, waiting up to `wait` for the
    // first one when there is none yet. after = 0 asks from the oldest kept.
    EventBatch EventsAfter(uint64_t after, size_t limit, std::chrono::milliseconds wait) const;
    uint64_t LastSequence() const;

    // Wakes every waiting reader for good: the service is stopping.
    void Close();

    // The loop's pulse, for the health check (GET /api/health): the loop calls Tick at every
    // turn, the HTTP threads read LastTick. An atomic, not the mutex: a turn costs the loop one
    // relaxed atomic write, and neither side ever waits for the other.
    using Clock = std::chrono::steady_clock;
    void Tick(Clock::time_point now);
    // When the loop last ticked; none before its first tick.
    std::optional<Clock::time_point> LastTick() const;

private:
    static_assert(std::atomic<Clock::rep>::is_always_lock_free);
    // Clock ticks since the clock's epoch; kNeverTicked before the first Tick.
    static constexpr Clock::rep kNeverTicked = std::numeric_limits<Clock::rep>::min();
    std::atomic<Clock::rep> lastTick_{kNeverTicked};

    const size_t keptEvents_;
    mutable std::mutex mutex_;
    mutable std::condition_variable changed_;
    FarmStatus status_;
    std::deque<FarmEvent> events_;
    uint64_t lastSequence_ = 0;
    bool closed_ = false;
};

}  // namespace rayfarm::service
