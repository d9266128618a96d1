#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <set>

#include "worker/job.h"

namespace rayfarm::worker {

// The jobs between the connection thread and the render threads, first in first out. Every
// job the coordinator sends gets exactly one answer (its pixels or a TileFailed), because
// each answer returns the job's credit; the queue keeps the cancels that make that true.
//
// A generation names one connection: starting a new one drops the queued jobs, and answers
// of an older generation are never forwarded (their tiles were requeued by the coordinator).
class JobQueue {
public:
    // Queues `job` behind the others, stamped with the current generation.
    void Push(Job job);
    // The oldest queued job of the current generation, waiting for one; nullopt once stopped.
    std::optional<Job> Pop();

    // The coordinator no longer wants this copy. True when it was still queued: it is dropped
    // and the caller answers for it. False when a render thread took it already: if that
    // thread still renders it, TakeCancelled tells it to answer "cancelled" instead.
    bool Cancel(const farm::TileKey& key);
    // True once for a copy cancelled after a render thread took it.
    bool TakeCancelled(const farm::TileKey& key);
    // Waits up to `delay`, less when the copy is cancelled or the queue stops (the test hook
    // that slows tiles down). False when the queue stopped.
    bool SleepUnlessCancelled(const farm::TileKey& key, std::chrono::milliseconds delay);

    // Drops the queued jobs and the pending cancels for a new connection; returns its
    // generation.
    uint64_t StartGeneration();
    uint64_t generation() const { return generation_.load(); }

    // Drops the queued jobs; Pop returns nullopt from now on.
    void Stop();

    size_t size() const;

private:
    mutable std::mutex mutex_;  // guards queue_, cancelled_, stopping_
    std::condition_variable jobReady_;
    std::condition_variable cancelledOrStopping_;
    std::deque<Job> queue_;
    // Cancelled copies that were no longer queued: being rendered, or already answered (the
    // entry stays until the next generation; at most one per cancel).
    std::set<farm::TileKey> cancelled_;
    bool stopping_ = false;
    std::atomic<uint64_t> generation_{1};
};

}  // namespace rayfarm::worker
