#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coordinator/credit_ledger.h"
#include "coordinator/tile_book.h"

namespace rayfarm::coordinator {

// Where a job on the board stands.
enum class JobState {
    kRunnable,   // dealt to workers whenever it is its turn
    kPaused,     // keeps its finished tiles and deals no more; copies in flight finish and count
    kDone,       // every tile is in the image
    kCancelled,  // given up by request: its copies in flight were cancelled
    kFailed,     // a tile failed too often (TileBook::Fail); its copies were cancelled
};
const char* Describe(JobState state);

// The scheduler of many jobs sharing one pool of workers, without sockets: the core of the
// long-lived service and of the one-shot `rayfarm render` (a board with one job) alike.
//
// Workers join the board once and stay across jobs; their credit is the board's
// (CreditLedger). Each job is a TileBook, keyed by its render id (every TileKey carries it),
// with its own tile states, fences, backups, deadlines, verification and blocklist: a worker
// blocked for one job's scene may still work for the others. Every order of every job goes to
// the board's one list, in the order the rules made them.
//
// Dealing: each free credit goes to the runnable job of highest priority that has work for
// that worker; among jobs of equal priority, to the one with the fewest copies in flight, then
// the one submitted first. Fewest in flight shares the workers evenly among equal jobs at
// every moment, so equal jobs get equal shares of the farm's time whatever their tiles cost
// (counting tiles dealt would give heavy tiles more of it), a job submitted behind a large one
// gets every freed worker until it has as many as the large one (it is not starved, and a
// small job finishes long before the large one), and nothing is remembered that could be
// owed: a job that ran alone for an hour builds up no claim on the workers later.
class JobBoard {
public:
    using Now = TileBook::Now;

    explicit JobBoard(Now now) : now_(std::move(now)) {}
    // The jobs' books hold on to the board's ledger and orders.
    JobBoard(const JobBoard&) = delete;
    JobBoard& operator=(const JobBoard&) = delete;

    // --- jobs ---
    // A new runnable job of `tileCount` tiles, dealt from the next Deal(). Every worker on the
    // board joins it. `renderId` must be new to the board. The book stays valid until Forget.
    TileBook& Add(uint64_t renderId, int tileCount, const TileBookRules& rules, int priority = 0);
    // Each false for a job the board does not have, or one that is over (done, cancelled,
    // failed); Pause and Resume also when it already is so.
    bool Pause(uint64_t renderId);
    bool Resume(uint64_t renderId);
    // Every copy in flight is cancelled (kCancel to its worker, so the worker is free within
    // the tile it is on, and its answer brings its credit back); later answers are fenced.
    bool Cancel(uint64_t renderId, const std::string& why);
    // Higher goes first; takes effect at the next Deal().
    bool SetPriority(uint64_t renderId, int priority);
    // Drops a job that is over; its answers are then answers for an unknown job: fenced.
    void Forget(uint64_t renderId);
    std::optional<JobState> StateOf(uint64_t renderId) const;
    // The job's book; null for a job the board does not have.
    TileBook* Book(uint64_t renderId);
    const TileBook* Book(uint64_t renderId) const;
    int JobCount() const { return int(jobs_.size()); }

    // --- workers ---
    // A worker that said hello: joins every job. A peer already on the board starts over.
    void Join(const std::string& peer, const std::string& name);
    // Gone: its copies of every job are void (each tile back to the front of its queue unless
    // another copy runs) and its credit is gone. Unknown peers are ignored.
    void Leave(const std::string& peer);
    // "Send me `count` more jobs": CreditLedger::Credit, with what it holds of every job.
    bool Credit(const std::string& peer, int count);
    bool Knows(const std::string& peer) const { return credit_.Knows(peer); }
    int Credits(const std::string& peer) const { return credit_.Credits(peer); }
    int InFlight(const std::string& peer) const;  // copies it holds, of every job
    int ReadyWorkers() const { return credit_.ReadyWorkers(); }

    // --- answers, routed to the job by key.renderId ---
    // True when the job still waits for this copy from this peer; false means fenced: a late
    // or foreign answer, or one for an unknown job or a job that is over, to be dropped.
    // Credit comes back only for a copy the board dealt this peer and still owes it: one it
    // holds, or one cancelled (its answer closes it). A fenced answer to anything else earns
    // nothing, so replaying or inventing answers cannot buy jobs.
    bool Answer(const std::string& peer, const farm::TileKey& key);
    // TileBook::Accept and Reject, for a copy Answer() said the board holds.
    Verdict Accept(const std::string& peer, const farm::TileKey& key);
    void Reject(const std::string& peer, const farm::TileKey& key, const std::string& reason);
    // TileBook::Fail, for a copy Answer() said the board holds. An error fails that job (its
    // copies are cancelled); the other jobs go on.
    [[nodiscard]] Status Fail(const std::string& peer, const farm::TileKey& key,
                              const std::string& message);

    // --- time ---
    // TileBook::ExpireDeadlines for every job with copies out, paused ones too (a hoarder must
    // lose a paused job's tiles as well). A job that errors fails (its copies cancelled); the
    // error of the first is returned, after every job was looked at.
    [[nodiscard]] Status ExpireDeadlines();
    // Deals every free credit: first the checks of every runnable job (highest priority
    // first), then pending tiles, each to the richest worker from the job whose turn it is
    // (see the class comment), then, with credit no pending tile wants, backup copies of the
    // stragglers of jobs with nothing left pending, by the same turns.
    void Deal();

    // What to send, in order, for every job; empties the list.
    std::vector<Order> TakeOrders();

private:
    struct Job {
        std::unique_ptr<TileBook> book;
        int priority = 0;
        uint64_t sequence = 0;  // submission order, the last tie-break
        JobState state = JobState::kRunnable;
    };

    Job* Find(uint64_t renderId);
    // The runnable job whose turn it is among those that serve `peer` and for which `wants`
    // holds; null for none.
    template <typename Wants>
    Job* Turn(const std::string& peer, const Wants& wants);
    // Marks the job over with `state`, cancelling its copies in flight.
    void End(Job& job, JobState state, const std::string& why);

    const Now now_;
    CreditLedger credit_;
    std::vector<Order> orders_;
    std::map<uint64_t, Job> jobs_;              // by render id
    std::map<std::string, std::string> names_;  // the workers on the board, by peer
    uint64_t nextSequence_ = 0;
};

}  // namespace rayfarm::coordinator
