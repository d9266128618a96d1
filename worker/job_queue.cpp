#include "worker/job_queue.h"

#include <algorithm>

namespace rayfarm::worker {

void JobQueue::Push(Job job) {
    job.generation = generation_.load();
    {
        std::lock_guard lock(mutex_);
        queue_.push_back(std::move(job));
    }
    jobReady_.notify_one();
}

std::optional<Job> JobQueue::Pop() {
    for (;;) {
        Job job;
        {
            std::unique_lock lock(mutex_);
            jobReady_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
            if (stopping_) return std::nullopt;
            job = std::move(queue_.front());
            queue_.pop_front();
        }
        if (job.generation == generation_.load()) return job;
    }
}

bool JobQueue::Cancel(const farm::TileKey& key) {
    {
        std::lock_guard lock(mutex_);
        auto it = std::find_if(queue_.begin(), queue_.end(),
                               [&](const Job& job) { return job.key == key; });
        if (it != queue_.end()) {
            queue_.erase(it);
            return true;
        }
        cancelled_.insert(key);
    }
    cancelledOrStopping_.notify_all();
    return false;
}

bool JobQueue::TakeCancelled(const farm::TileKey& key) {
    std::lock_guard lock(mutex_);
    return cancelled_.erase(key) > 0;
}

bool JobQueue::SleepUnlessCancelled(const farm::TileKey& key, std::chrono::milliseconds delay) {
    std::unique_lock lock(mutex_);
    cancelledOrStopping_.wait_for(lock, delay,
                                  [&] { return stopping_ || cancelled_.count(key) > 0; });
    return !stopping_;
}

uint64_t JobQueue::StartGeneration() {
    std::lock_guard lock(mutex_);
    queue_.clear();
    cancelled_.clear();  // answers of the old generation are dropped anyway
    return ++generation_;
}

void JobQueue::Stop() {
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
        queue_.clear();
    }
    jobReady_.notify_all();
    cancelledOrStopping_.notify_all();
}

size_t JobQueue::size() const {
    std::lock_guard lock(mutex_);
    return queue_.size();
}

}  // namespace rayfarm::worker
