#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "common/farm/tile_key.h"
#include "common/net/heartbeat.h"
#include "common/util/status.h"
#include "coordinator/credit_ledger.h"

namespace rayfarm::coordinator {

// The default deadline, when no tile timeout is given. A peer that takes tiles and never
// answers (a hoarder: it heartbeats, so it is never declared dead) must lose them, or it stalls
// the render once both copies of a tile are its. A copy is given up after
//   max(kDefaultDeadlineFloorSeconds, kDefaultDeadlineMedianMultiple x median deal-to-result
//   time of the tiles accepted so far), doubled for each time this tile's copies expired.
// 20 x the median is far past the spread of honest tiles (backups already start at 3 x), the
// floor keeps fast renders and the first tiles (no median yet) from being cut short, and the
// doubling lets any honestly heavy tile finish in the end. An expiry voids the copy and
// requeues the tile; it counts against the worker (maxTileAttempts of them block it) only once
// the farm has a median to measure it by, and never against the tile.
inline constexpr double kDefaultDeadlineMedianMultiple = 20;
inline constexpr double kDefaultDeadlineFloorSeconds = 60;

// Workers that left, remembered by each render: a blocked one that says hello again on the
// same connection stays blocked, and a liar caught after it left is still named. Every
// connection is a new peer, so a long render (a service's job) sees workers come and go
// without end: only the latest departures are kept; an older one is named "(gone)".
inline constexpr size_t kDepartedWorkersKept = 64;

// The rules of dealing, from FarmOptions (which documents each).
struct TileBookRules {
    int maxTileAttempts = 3;  // failures of one tile (by distinct workers), and of one worker
    bool speculate = true;
    double speculateAfterSeconds = 2;
    double speculateMedianMultiple = 3;
    double tileTimeoutSeconds = 0;  // 0: the default deadline above
    double defaultDeadlineFloorSeconds = kDefaultDeadlineFloorSeconds;
    double defaultDeadlineMedianMultiple = kDefaultDeadlineMedianMultiple;
    // Exact verification (verify.h): the fraction of tiles that get a second opinion, chosen
    // from the seed. 0: none, and the coordinator never renders.
    double verifyFraction = 0;
    uint64_t verifySeed = 0;
};

// What the book asks the broker to send. The book never touches a socket: the broker drains
// these after every call and turns each into a message.
struct Order {
    enum class Kind {
        kDeal,    // send TileJob `key` to `peer`
        kCancel,  // send CancelTile `key` to `peer`: that copy is no longer wanted
        // Render tile `key.tileIndex` in the coordinator itself and hand the result to
        // Judge(): the check of a held result when no other worker is left, or the third
        // opinion when two workers disagree. `peer` is empty.
        kRenderHere,
        // `peer` lied (verification caught it): the tile's result it sent is worthless; take
        // it out of the image (and say so in the journal), or drop it where it is held.
        kDiscard,
    };
    Kind kind;
    std::string peer;
    farm::TileKey key;

    bool operator==(const Order&) const = default;
};

// What the broker does with a result the book accepted.
enum class Verdict {
    kIntoImage,  // the tile is done: its pixels go into the image
    kHold,       // the first result of a tile to verify: held, not in the image, until checked
    kCompare,    // the check of a held result: compare the bytes and tell Checked()
};

// The farm's bookkeeping of one render (one job of the JobBoard), without sockets: which tile
// is pending, out (on which workers, since when, as which attempt) or done; each worker's
// failures and blocking for this render. The workers' credit is the board's (CreditLedger),
// shared by every job; orders go to the board's one list. Time comes from the injected `now`,
// so every rule (backups, deadlines) is testable tick by tick.
//
// Workers are named by the broker's handle for them (the ROUTER routing id). Every answer
// from a worker first goes through JobBoard::Answer(), which asks Holds() here, returns the
// credit the job took and fences answers for copies the book no longer holds.
//
// The board chooses which worker and which job come next (job_board.h); the book chooses
// which of its tiles: PickTile(), a check (DealChecks) or a backup (BackupFor).
//
// One file per concern: tile_book.cpp (workers and their answers), tile_book_dealing.cpp,
// tile_book_time.cpp (backups and deadlines), tile_book_verification.cpp (--verify).
class TileBook {
public:
    using Now = std::function<net::Clock::time_point()>;

    // `credit` and `orders` are the board's and outlive the book.
    TileBook(uint64_t renderId, int tileCount, const TileBookRules& rules, Now now,
             CreditLedger& credit, std::vector<Order>& orders);

    // --- workers (the board tells every job) ---
    // A worker that said hello. `name` ("w3") is what log lines call it. A worker this render
    // blocked stays blocked.
    void Join(const std::string& peer, const std::string& name);
    // The worker is gone (dead, left, said hello again): its copies are void; a tile with no
    // other copy in flight goes back to the front of the queue. Unknown peers are ignored.
    void Leave(const std::string& peer);

    // --- answers ---
    // True when the book still waits for this copy from this peer; false means fenced: a late
    // or foreign answer, to be dropped.
    bool Holds(const std::string& peer, const farm::TileKey& key) const;
    // The copy's result passed ResultCheck. A tile not to verify is done: its pixels go into
    // the image and the other copy (if any) is cancelled. A tile to verify is held (kHold):
    // a check copy goes to another worker (a backup copy already out on one is kept as the
    // check), or to the coordinator when no other worker is left; the check's own result is
    // kCompare. Only for a copy Holds().
    Verdict Accept(const std::string& peer, const farm::TileKey& key);

    // --- verification ---
    // The bytes of the check (kCompare) of tile `tileIndex` against the held result: the same,
    // and the tile is done (the held result goes into the image); different, and one of the
    // two workers lied: the coordinator renders the tile (kRenderHere) to tell which.
    void Checked(int tileIndex, bool same);
    // True when the book waits for the coordinator's own render of the tile (a kRenderHere
    // order not yet judged); another own result of it is stale, to be dropped.
    bool WantsOwnResult(int tileIndex) const;
    // The coordinator's own render of the tile, compared with the held result and with the
    // check that disagreed with it (`checkMatches` is ignored when the coordinator was the
    // check). The tile is done with the coordinator's result, which goes into the image;
    // every worker whose bytes differ from it lied: it is blocked for the rest of the render,
    // and every tile whose result it sent is discarded (kDiscard) and rendered again. Only
    // when WantsOwnResult(tileIndex).
    void Judge(int tileIndex, bool claimMatches, bool checkMatches);
    bool Verifies(int tileIndex) const { return verify_[size_t(tileIndex)]; }
    int OwnRendersPending() const;  // kRenderHere orders not yet judged
    // The copy failed: counted against the tile and the worker. A worker with maxTileAttempts
    // failures is blocked (no more tiles). Errors when the tile has failed maxTileAttempts
    // times: the render cannot finish. Only for a copy Holds().
    [[nodiscard]] Status Fail(const std::string& peer, const farm::TileKey& key,
                              const std::string& message);

    // The copy's result is forged or broken (ResultCheck said why): it is dropped, the worker
    // is blocked for the rest of the render and every copy it holds is void, each tile going
    // back to the queue unless its other copy still runs. Not a failure of the tile: the tile
    // is fine, the peer is not. Only for a copy Holds().
    void Reject(const std::string& peer, const farm::TileKey& key, const std::string& reason);
    // The worker can do no work for this render (it cannot load the scene, by its own word):
    // blocked, its copies void, as for Reject. Unknown peers are ignored. Blocked for this
    // render only: other jobs' scenes may suit it. The credit of its void copies comes back
    // with its answers to them, for other jobs.
    void Block(const std::string& peer, const std::string& why);
    // The tile is already in the image (a resumed render's journal had it): never dealt.
    // Only for a pending tile, before it was ever dealt.
    void MarkDone(int tileIndex);
    // Deals pending tiles in `order` (every tile index once; the farm passes
    // render::SpreadTileOrder, so that tiles done estimate work done) instead of by index.
    // Requeued tiles still go first. Only before any tile was dealt.
    void SetDealOrder(const std::vector<int>& order);

    // --- time ---
    // Gives up every copy out longer than its deadline: the explicit tile timeout (a failure
    // of the tile and of its worker, whose copy is cancelled; errors as Fail does), or else the
    // default deadline (kDefaultDeadlineMedianMultiple; never an error).
    [[nodiscard]] Status ExpireDeadlines();
    // --- dealing (JobBoard::Deal chooses worker and job, then calls these) ---
    // Deals the check of each held result to the richest worker other than its claimant, or
    // to the coordinator when no other is left. First of all: each holds a result in memory.
    void DealChecks();
    // The pending tile `peer` should take next (not back to the worker a tile just failed on
    // while another can take it), or -1. Only for a peer this render serves.
    int PickTile(const std::string& peer) const;
    // Deals PickTile(peer), which must be a tile, to `peer`.
    void DealPending(const std::string& peer);
    // The tile that should get a backup copy on `peer`: the lone copy out on another worker
    // for longest, past the backup threshold; -1 for none, and always without speculation.
    int BackupFor(const std::string& peer);
    void DealBackup(int tileIndex, const std::string& peer);
    // Cancels every copy in flight (kCancel to its worker, whose answer returns the credit)
    // and drops the coordinator's own renders: the render is given up and deals no more.
    void CancelAll(const std::string& why);

    // --- state ---
    uint64_t renderId() const { return renderId_; }
    bool Complete() const { return done_ == int(tiles_.size()); }
    int tilesDone() const { return done_; }
    int tileCount() const { return int(tiles_.size()); }
    bool HasPending() const { return !pending_.empty(); }
    bool Knows(const std::string& peer) const { return workers_.count(peer) > 0; }
    bool Blocked(const std::string& peer) const;
    // Joined and not blocked for this render: it may be dealt this render's tiles.
    bool Serves(const std::string& peer) const;
    int InFlight(const std::string& peer) const;
    int InFlight() const { return copiesOut_; }               // copies out on every worker
    int UsableWorkers() const;                                // joined and not blocked
    size_t DepartedKept() const { return departed_.size(); }  // at most kDepartedWorkersKept

    struct Counters {
        int tilesRequeued = 0;  // tiles given back to the queue after a death or failure
        int tileFailures = 0;
        int backupCopies = 0;  // speculative second copies dealt
        int backupWins = 0;    // tiles whose backup copy finished first
        int tilesTimedOut = 0;
        int resultsRejected = 0;         // results that failed ResultCheck
        int tilesChecked = 0;            // verified tiles whose second opinion came (--verify)
        int mismatches = 0;              // second opinions that differed from the held result
        int ownRenders = 0;              // tiles the coordinator rendered itself (kRenderHere)
        int tilesDiscarded = 0;          // results of liars taken back out and rendered again
        std::vector<std::string> liars;  // names of the workers verification caught
    };
    const Counters& counters() const { return counters_; }

private:
    // kChecking: a tile to verify whose first result is held; its copies in flight are
    // checks, dealt to other workers than the claimant's.
    enum class Stage { kPending, kOut, kChecking, kDone };
    // One copy of a tile dealt to a worker.
    struct Copy {
        std::string peer;
        int attempt = 0;
        net::Clock::time_point dealt;
        bool backup = false;  // the speculative second copy
    };
    struct Tile {
        Stage stage = Stage::kPending;
        int attempts = 0;  // copies dealt so far: the next copy's attempt number
        int failures = 0;
        int expiries = 0;  // copies given up at the default deadline: each doubles it
        int timeouts = 0;  // copies given up at the explicit tile timeout
        std::vector<std::string> failedOn;  // distinct workers that reported it failed
        std::vector<Copy> copies;           // in flight: one, or two while a backup runs
        std::string lastFailedPeer;
        // The worker whose result is held (kChecking) or in the image (kDone); empty for the
        // coordinator's own result and for a tile from the journal.
        std::string claimedBy;
        std::string checker;      // the worker whose check disagreed, while the coordinator judges
        bool ownPending = false;  // the coordinator renders it (kRenderHere, not yet judged)
    };
    // One worker, as this render sees it; its credit is the board's.
    struct WorkerBook {
        std::string name;
        int failures = 0;
        bool blocked = false;
        bool liar = false;          // caught by verification (blocked too)
        std::vector<int> inFlight;  // tile indices
    };
    // A worker that left: what is kept of it (kDepartedWorkersKept).
    struct Departed {
        std::string peer;
        std::string name;
        bool blocked = false;
        bool liar = false;
    };

    Tile* Find(const farm::TileKey& key);
    const Tile* Find(const farm::TileKey& key) const;
    WorkerBook* Find(const std::string& peer);
    const Copy* FindCopy(const Tile& tile, const std::string& peer, int attempt) const;
    // Takes tile `index` off `peer`'s copies in flight.
    void TakeOff(WorkerBook& worker, int index);
    // The lone copy out on another worker than `peer` for longest, if past `threshold`; -1.
    int OldestStraggler(const std::string& peer, double threshold) const;
    double BackupThresholdSeconds();
    // The median deal-to-result time of the accepted tiles, 0 before any.
    double MedianLatency();
    // The default deadline (kDefaultDeadlineMedianMultiple) of the copies of `tile`.
    double DefaultDeadlineSeconds(const Tile& tile);
    Status ExpireAtTimeout();
    void ExpireAtDefaultDeadline();
    // Counts a failure against the worker; blocks it at maxTileAttempts.
    void Strike(const std::string& peer);
    void DealCopy(int index, const std::string& peer, bool backup);
    // Takes the copy off its worker's list and orders the cancel (the worker answers, which
    // returns its credit through Answer).
    void Cancel(int index, const Copy& copy, const std::string& why);
    // The copy has already been taken off the tile and its worker. `observed`: the
    // coordinator saw it (a timeout), rather than taking a peer's word for it.
    Status RecordFailure(int index, const std::string& peer, const std::string& message,
                         bool observed = false);
    void Requeue(int index);
    // Takes every copy off `worker` and its tiles; a tile left with none is requeued.
    void VoidCopies(const std::string& peer, WorkerBook& worker);
    std::string NameOf(const std::string& peer) const;
    const Departed* FindDeparted(const std::string& peer) const;
    // Remembers a worker that left, forgetting the oldest past kDepartedWorkersKept.
    void RememberDeparted(Departed departed);
    bool AnyUsableWorkerBut(const std::string& peer) const;
    // A tile whose last copy in flight is gone: back to the queue, or, for a held result,
    // its check dealt again.
    void Redeal(int index);
    void RenderHere(int index);
    // `peer` lied: blocked, and every tile it claimed discarded and dealt again.
    void Distrust(const std::string& peer, const std::string& why);

    const uint64_t renderId_;
    const TileBookRules rules_;
    const Now now_;
    CreditLedger& credit_;
    std::vector<Order>& orders_;
    std::vector<Tile> tiles_;
    std::deque<int> pending_;
    int done_ = 0;
    std::map<std::string, WorkerBook> workers_;  // by peer
    int copiesOut_ = 0;                          // the sum of the workers' inFlight
    std::vector<bool> verify_;                   // by tile: gets a second opinion
    std::deque<int> checks_;                     // held results whose check is yet to be dealt
    std::deque<Departed> departed_;              // the oldest first
    Counters counters_;
    std::vector<double> latencies_;  // deal-to-result seconds of accepted tiles
    double medianLatency_ = 0;
    size_t medianOf_ = 0;  // latencies_.size() when medianLatency_ was computed
};

}  // namespace rayfarm::coordinator
