#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "common/farm/tile_key.h"

namespace rayfarm::coordinator {

// Credit a worker may ask for in one Credit message; more is a broken or hostile peer and is
// ignored. 4096 is far above any real machine's render threads times credits per thread.
inline constexpr int kMaxCreditRequest = 4096;
// The most jobs one worker may hold at once (credit plus tiles in flight, of every job on the
// board), whatever it asks for: 64 render threads at the default two credits each. A peer that
// claims thousands of threads cannot take the whole queue, and a real machine past this cap is
// still kept busy.
inline constexpr int kMaxWorkerCredits = 128;

// The credit of every worker on the board: how many more tiles each may be sent, whatever
// job they are of. A worker joins the board once and keeps its credit across jobs; the jobs'
// TileBooks spend it (a deal) and owe it (a cancelled copy, whose answer brings it back).
// Credit moves only here, so the trust rules (a cap per worker, credit earned back only by
// answers to jobs the board dealt) hold for every job alike.
class CreditLedger {
public:
    // A worker that said hello: no credit until it asks. Again for a known peer: starts over.
    void Join(const std::string& peer);
    // Gone: its credit and what it was owed go with it. Unknown peers are ignored.
    void Leave(const std::string& peer);
    // "Send me `count` more jobs", while it holds `inFlight` copies of the board's jobs. False
    // (and ignored) for an unknown peer or a `count` that is negative or above
    // kMaxCreditRequest. What it holds (credit, copies in flight and owed answers) is capped at
    // kMaxWorkerCredits; the excess is dropped.
    bool Credit(const std::string& peer, int count, int inFlight);

    // A copy dealt to `peer`: one credit spent. Only for a peer with credit.
    void Spend(const std::string& peer);
    // A copy of `peer`'s that the board no longer wants: its answer is still owed and brings
    // the credit back (once). Unknown peers are ignored.
    void Owe(const std::string& peer, const farm::TileKey& key);
    // `peer` answered `key`; `held` says whether a job still waited for that copy. Credit comes
    // back for a held copy or an owed one, never past the most it was granted at once; a
    // replayed or invented answer earns nothing. Unknown peers are ignored.
    void Repay(const std::string& peer, const farm::TileKey& key, bool held);

    bool Knows(const std::string& peer) const { return workers_.count(peer) > 0; }
    int Credits(const std::string& peer) const;  // jobs it may be sent now
    int Owed(const std::string& peer) const;     // cancelled copies whose answer is owed
    int ReadyWorkers() const;                    // joined and granted credit at least once
    // The worker with the most credit that `eligible` accepts, or "" when none has credit: it
    // has the most room, and a fast worker, returning credits sooner, comes up more often.
    // Ties go to the first peer in order.
    std::string Richest(const std::function<bool(const std::string&)>& eligible) const;

private:
    struct Account {
        int credits = 0;
        int maxCredits = 0;  // the most this worker has been granted at once
        // Copies cancelled whose answer (and so credit) is still owed; at most
        // kMaxWorkerCredits, as every entry was once a job it held.
        std::vector<farm::TileKey> owed;
    };

    Account* Find(const std::string& peer);

    std::map<std::string, Account> workers_;  // by peer
};

}  // namespace rayfarm::coordinator
