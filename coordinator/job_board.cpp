#include "coordinator/job_board.h"

#include <algorithm>

#include "common/util/check.h"
#include "common/util/log.h"

namespace rayfarm::coordinator {

const char* Describe(JobState state) {
    switch (state) {
        case JobState::kRunnable:
            return "runnable";
        case JobState::kPaused:
            return "paused";
        case JobState::kDone:
            return "done";
        case JobState::kCancelled:
            return "cancelled";
        case JobState::kFailed:
            return "failed";
    }
    return "unknown";
}

TileBook& JobBoard::Add(uint64_t renderId, int tileCount, const TileBookRules& rules,
                        int priority) {
    RAYFARM_CHECK(jobs_.count(renderId) == 0);
    Job job;
    job.book = std::make_unique<TileBook>(renderId, tileCount, rules, now_, credit_, orders_);
    job.priority = priority;
    job.sequence = nextSequence_++;
    for (const auto& [peer, name] : names_) job.book->Join(peer, name);
    return *jobs_.emplace(renderId, std::move(job)).first->second.book;
}

bool JobBoard::Pause(uint64_t renderId) {
    Job* job = Find(renderId);
    if (!job || StateOf(renderId) != JobState::kRunnable) return false;
    job->state = JobState::kPaused;
    return true;
}

bool JobBoard::Resume(uint64_t renderId) {
    Job* job = Find(renderId);
    if (!job || StateOf(renderId) != JobState::kPaused) return false;
    job->state = JobState::kRunnable;
    return true;
}

bool JobBoard::Cancel(uint64_t renderId, const std::string& why) {
    Job* job = Find(renderId);
    const std::optional<JobState> state = StateOf(renderId);
    if (!job || (state != JobState::kRunnable && state != JobState::kPaused)) return false;
    End(*job, JobState::kCancelled, why);
    return true;
}

bool JobBoard::SetPriority(uint64_t renderId, int priority) {
    Job* job = Find(renderId);
    const std::optional<JobState> state = StateOf(renderId);
    if (!job || (state != JobState::kRunnable && state != JobState::kPaused)) return false;
    job->priority = priority;
    return true;
}

void JobBoard::Forget(uint64_t renderId) {
    const std::optional<JobState> state = StateOf(renderId);
    RAYFARM_CHECK(state != JobState::kRunnable && state != JobState::kPaused);
    jobs_.erase(renderId);
}

std::optional<JobState> JobBoard::StateOf(uint64_t renderId) const {
    auto it = jobs_.find(renderId);
    if (it == jobs_.end()) return std::nullopt;
    const Job& job = it->second;
    // Done is the book's to say: a liar caught late takes tiles back out of a finished image.
    const bool live = job.state == JobState::kRunnable || job.state == JobState::kPaused;
    if (live && job.book->Complete()) return JobState::kDone;
    return job.state;
}

TileBook* JobBoard::Book(uint64_t renderId) {
    Job* job = Find(renderId);
    return job ? job->book.get() : nullptr;
}

const TileBook* JobBoard::Book(uint64_t renderId) const {
    auto it = jobs_.find(renderId);
    return it == jobs_.end() ? nullptr : it->second.book.get();
}

void JobBoard::Join(const std::string& peer, const std::string& name) {
    if (Knows(peer)) Leave(peer);
    credit_.Join(peer);
    names_[peer] = name;
    for (auto& [id, job] : jobs_) job.book->Join(peer, name);
}

void JobBoard::Leave(const std::string& peer) {
    if (!Knows(peer)) return;
    for (auto& [id, job] : jobs_) job.book->Leave(peer);
    credit_.Leave(peer);
    names_.erase(peer);
}

bool JobBoard::Credit(const std::string& peer, int count) {
    return credit_.Credit(peer, count, InFlight(peer));
}

int JobBoard::InFlight(const std::string& peer) const {
    int copies = 0;
    for (const auto& [id, job] : jobs_) copies += job.book->InFlight(peer);
    return copies;
}

bool JobBoard::Answer(const std::string& peer, const farm::TileKey& key) {
    if (!Knows(peer)) return false;
    const TileBook* book = Book(key.renderId);
    const bool held = book && book->Holds(peer, key);
    credit_.Repay(peer, key, held);
    return held;
}

Verdict JobBoard::Accept(const std::string& peer, const farm::TileKey& key) {
    TileBook* book = Book(key.renderId);
    RAYFARM_CHECK(book);
    return book->Accept(peer, key);
}

void JobBoard::Reject(const std::string& peer, const farm::TileKey& key,
                      const std::string& reason) {
    TileBook* book = Book(key.renderId);
    RAYFARM_CHECK(book);
    book->Reject(peer, key, reason);
}

Status JobBoard::Fail(const std::string& peer, const farm::TileKey& key,
                      const std::string& message) {
    Job* job = Find(key.renderId);
    RAYFARM_CHECK(job);
    Status status = job->book->Fail(peer, key, message);
    if (!status.ok()) End(*job, JobState::kFailed, status.message());
    return status;
}

Status JobBoard::ExpireDeadlines() {
    Status first = Status::Ok();
    for (auto& [id, job] : jobs_) {
        if (job.book->InFlight() == 0) continue;
        Status status = job.book->ExpireDeadlines();
        if (status.ok()) continue;
        End(job, JobState::kFailed, status.message());
        if (first.ok()) first = status;
    }
    return first;
}

template <typename Wants>
JobBoard::Job* JobBoard::Turn(const std::string& peer, const Wants& wants) {
    // Highest priority first; among equals, fewest copies in flight (see the class comment),
    // then the first submitted. O(jobs) per deal: cheap against a tile's render time.
    Job* best = nullptr;
    for (auto& [id, job] : jobs_) {
        if (job.state != JobState::kRunnable || job.book->Complete()) continue;
        if (best) {
            if (job.priority < best->priority) continue;
            if (job.priority == best->priority) {
                const int inFlight = job.book->InFlight();
                const int bestInFlight = best->book->InFlight();
                if (inFlight > bestInFlight) continue;
                if (inFlight == bestInFlight && job.sequence > best->sequence) continue;
            }
        }
        if (!job.book->Serves(peer) || !wants(*job.book)) continue;
        best = &job;
    }
    return best;
}

void JobBoard::Deal() {
    // Checks first: each holds a result in the coordinator's memory until it comes back.
    std::vector<Job*> runnable;
    for (auto& [id, job] : jobs_) {
        if (job.state == JobState::kRunnable && !job.book->Complete()) runnable.push_back(&job);
    }
    std::stable_sort(runnable.begin(), runnable.end(), [](const Job* a, const Job* b) {
        return a->priority != b->priority ? a->priority > b->priority : a->sequence < b->sequence;
    });
    for (Job* job : runnable) job->book->DealChecks();

    std::vector<std::string> skipped;  // nothing suits them this round
    auto notSkipped = [&](const std::string& peer) {
        return std::find(skipped.begin(), skipped.end(), peer) == skipped.end();
    };
    const auto anyPending = [&] {
        return std::any_of(runnable.begin(), runnable.end(),
                           [](const Job* job) { return job->book->HasPending(); });
    };
    while (anyPending()) {
        const std::string peer = credit_.Richest(notSkipped);
        if (peer.empty()) return;
        Job* job = Turn(peer, [&](const TileBook& book) {
            return book.HasPending() && book.PickTile(peer) >= 0;
        });
        if (!job) {
            skipped.push_back(peer);
            continue;
        }
        job->book->DealPending(peer);
    }
    // Only credit no pending tile wants gets here (a worker with credit and nothing to take
    // returned above), so a backup never delays a tile that has not been dealt yet.
    for (;;) {
        const std::string peer = credit_.Richest(notSkipped);
        if (peer.empty()) return;
        Job* job = Turn(
            peer, [&](TileBook& book) { return !book.HasPending() && book.BackupFor(peer) >= 0; });
        if (!job) {
            skipped.push_back(peer);
            continue;
        }
        job->book->DealBackup(job->book->BackupFor(peer), peer);
    }
}

std::vector<Order> JobBoard::TakeOrders() {
    std::vector<Order> orders = std::move(orders_);
    orders_.clear();
    return orders;
}

JobBoard::Job* JobBoard::Find(uint64_t renderId) {
    auto it = jobs_.find(renderId);
    return it == jobs_.end() ? nullptr : &it->second;
}

void JobBoard::End(Job& job, JobState state, const std::string& why) {
    job.state = state;
    job.book->CancelAll(why);
    spdlog::info("farm: render {}: {} ({}); {} of {} tiles were done",
                 farm::ShortRenderId(job.book->renderId()), Describe(state), why,
                 job.book->tilesDone(), job.book->tileCount());
}

}  // namespace rayfarm::coordinator
