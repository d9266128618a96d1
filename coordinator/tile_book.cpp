#include "coordinator/tile_book.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/util/check.h"
#include "common/util/log.h"
#include "coordinator/verify.h"

namespace rayfarm::coordinator {

TileBook::TileBook(uint64_t renderId, int tileCount, const TileBookRules& rules, Now now,
                   CreditLedger& credit, std::vector<Order>& orders)
    : renderId_(renderId),
      rules_(rules),
      now_(std::move(now)),
      credit_(credit),
      orders_(orders),
      tiles_(size_t(tileCount)),
      verify_(TilesToVerify(rules.verifySeed, tileCount, rules.verifyFraction)) {
    for (int i = 0; i < tileCount; ++i) pending_.push_back(i);
}

void TileBook::MarkDone(int tileIndex) {
    RAYFARM_CHECK(tileIndex >= 0 && tileIndex < int(tiles_.size()));
    Tile& tile = tiles_[size_t(tileIndex)];
    RAYFARM_CHECK(tile.stage == Stage::kPending && tile.attempts == 0);
    tile.stage = Stage::kDone;
    pending_.erase(std::find(pending_.begin(), pending_.end(), tileIndex));
    ++done_;
}

void TileBook::SetDealOrder(const std::vector<int>& order) {
    RAYFARM_CHECK(order.size() == tiles_.size());
    std::vector<uint8_t> seen(tiles_.size(), 0);
    std::deque<int> pending;
    for (int index : order) {
        RAYFARM_CHECK(index >= 0 && index < int(tiles_.size()) && !seen[size_t(index)]);
        seen[size_t(index)] = 1;
        const Tile& tile = tiles_[size_t(index)];
        RAYFARM_CHECK(tile.attempts == 0);
        if (tile.stage == Stage::kPending) pending.push_back(index);
    }
    pending_ = std::move(pending);
}

void TileBook::Join(const std::string& peer, const std::string& name) {
    WorkerBook worker;
    worker.name = name;
    if (const Departed* departed = FindDeparted(peer)) {
        worker.blocked = departed->blocked;
        worker.liar = departed->liar;
        std::erase_if(departed_, [&](const Departed& d) { return d.peer == peer; });
    }
    workers_.insert_or_assign(peer, std::move(worker));
}

void TileBook::Leave(const std::string& peer) {
    WorkerBook* worker = Find(peer);
    if (!worker) return;
    VoidCopies(peer, *worker);
    RememberDeparted({peer, worker->name, worker->blocked, worker->liar});
    workers_.erase(peer);
}

const TileBook::Departed* TileBook::FindDeparted(const std::string& peer) const {
    auto it = std::find_if(departed_.begin(), departed_.end(),
                           [&](const Departed& d) { return d.peer == peer; });
    return it == departed_.end() ? nullptr : &*it;
}

void TileBook::RememberDeparted(Departed departed) {
    std::erase_if(departed_, [&](const Departed& d) { return d.peer == departed.peer; });
    departed_.push_back(std::move(departed));
    if (departed_.size() > kDepartedWorkersKept) departed_.pop_front();
}

void TileBook::TakeOff(WorkerBook& worker, int index) {
    copiesOut_ -= int(std::erase(worker.inFlight, index));
}

void TileBook::VoidCopies(const std::string& peer, WorkerBook& worker) {
    // Its copies are void whatever happens next; a tile whose other copy still runs on
    // another worker waits for that one instead of going back to the queue.
    for (int index : worker.inFlight) {
        Tile& tile = tiles_[size_t(index)];
        if (tile.stage != Stage::kOut && tile.stage != Stage::kChecking) continue;
        std::erase_if(tile.copies, [&](const Copy& c) { return c.peer == peer; });
        if (tile.copies.empty()) Redeal(index);
    }
    copiesOut_ -= int(worker.inFlight.size());
    worker.inFlight.clear();
}

bool TileBook::Holds(const std::string& peer, const farm::TileKey& key) const {
    if (workers_.count(peer) == 0) return false;
    const Tile* tile = Find(key);
    return tile && (tile->stage == Stage::kOut || tile->stage == Stage::kChecking) &&
           FindCopy(*tile, peer, key.attempt) != nullptr;
}

Verdict TileBook::Accept(const std::string& peer, const farm::TileKey& key) {
    Tile* tile = Find(key);
    RAYFARM_CHECK(tile && FindCopy(*tile, peer, key.attempt));
    TakeOff(*Find(peer), key.tileIndex);
    auto isWinner = [&](const Copy& c) { return c.peer == peer && c.attempt == key.attempt; };
    if (tile->stage == Stage::kChecking) {
        // The second opinion: the caller compares it with the held result.
        std::erase_if(tile->copies, isWinner);
        const std::vector<Copy> others = std::move(tile->copies);
        tile->copies.clear();
        for (const Copy& copy : others) Cancel(key.tileIndex, copy, "the check is in");
        tile->checker = peer;
        return Verdict::kCompare;
    }
    const Copy& winner = *FindCopy(*tile, peer, key.attempt);
    latencies_.push_back(net::SecondsBetween(winner.dealt, now_()));
    if (winner.backup) {
        ++counters_.backupWins;
        spdlog::info("farm: render {}: worker {}: backup copy of tile {} won",
                     farm::ShortRenderId(renderId_), NameOf(peer), key.tileIndex);
    }
    tile->claimedBy = peer;
    if (verify_[size_t(key.tileIndex)]) {
        // Held until checked. A copy still out on another worker (a backup) is the check.
        tile->stage = Stage::kChecking;
        std::erase_if(tile->copies, isWinner);
        std::vector<Copy> sameWorker;
        std::erase_if(tile->copies, [&](const Copy& c) {
            if (c.peer == peer) sameWorker.push_back(c);
            return c.peer == peer;
        });
        for (const Copy& copy : sameWorker) {
            Cancel(key.tileIndex, copy, "a check must come from another worker");
        }
        if (tile->copies.empty()) Redeal(key.tileIndex);
        return Verdict::kHold;
    }
    const std::vector<Copy> copies = std::move(tile->copies);
    tile->copies.clear();
    tile->stage = Stage::kDone;
    ++done_;
    for (const Copy& copy : copies) {
        if (copy.peer != peer || copy.attempt != key.attempt) {
            Cancel(key.tileIndex, copy, "the other copy finished first");
        }
    }
    return Verdict::kIntoImage;
}

void TileBook::Checked(int tileIndex, bool same) {
    RAYFARM_CHECK(tileIndex >= 0 && tileIndex < tileCount());
    Tile& tile = tiles_[size_t(tileIndex)];
    RAYFARM_CHECK(tile.stage == Stage::kChecking && !tile.checker.empty() && !tile.ownPending);
    if (same) {
        ++counters_.tilesChecked;
        tile.stage = Stage::kDone;
        tile.checker.clear();
        ++done_;
        return;
    }
    ++counters_.mismatches;
    spdlog::warn(
        "farm: render {}: tile {}: the results of workers {} and {} differ; the "
        "coordinator renders it to tell which lied",
        farm::ShortRenderId(renderId_), tileIndex, NameOf(tile.claimedBy), NameOf(tile.checker));
    RenderHere(tileIndex);
}

bool TileBook::WantsOwnResult(int tileIndex) const {
    return tileIndex >= 0 && tileIndex < tileCount() && tiles_[size_t(tileIndex)].ownPending;
}

int TileBook::OwnRendersPending() const {
    return int(std::count_if(tiles_.begin(), tiles_.end(),
                             [](const Tile& tile) { return tile.ownPending; }));
}

void TileBook::Judge(int tileIndex, bool claimMatches, bool checkMatches) {
    RAYFARM_CHECK(WantsOwnResult(tileIndex));
    Tile& tile = tiles_[size_t(tileIndex)];
    RAYFARM_CHECK(tile.stage == Stage::kChecking && tile.copies.empty());
    const std::string claimant = tile.claimedBy;
    const std::string checker = tile.checker;
    // The coordinator's own bytes go into the image: no later verdict on a worker can touch
    // this tile.
    tile.ownPending = false;
    tile.stage = Stage::kDone;
    tile.claimedBy.clear();
    tile.checker.clear();
    ++done_;
    ++counters_.tilesChecked;
    if (checker.empty() && !claimMatches) ++counters_.mismatches;  // the coordinator checked
    const std::string tileName = "tile " + std::to_string(tileIndex);
    if (!claimMatches) {
        Distrust(claimant, "its result for " + tileName + " is not the coordinator's own");
    }
    if (!checker.empty() && !checkMatches) {
        Distrust(checker, "its check of " + tileName + " is not the coordinator's own");
    }
}

void TileBook::RenderHere(int index) {
    tiles_[size_t(index)].ownPending = true;
    ++counters_.ownRenders;
    orders_.push_back({Order::Kind::kRenderHere, "", farm::TileKey{renderId_, index, 0}});
}

void TileBook::Distrust(const std::string& peer, const std::string& why) {
    if (peer.empty()) return;
    const std::string name = NameOf(peer);
    if (WorkerBook* worker = Find(peer)) {
        if (worker->liar) return;
        worker->liar = true;
        Block(peer, why);
    } else {
        const Departed* departed = FindDeparted(peer);
        if (departed && departed->liar) return;
        spdlog::warn("farm: render {}: worker {} (gone) is blocked for the rest of the render: {}",
                     farm::ShortRenderId(renderId_), name, why);
        RememberDeparted({peer, name, true, true});  // not to come back
    }
    counters_.liars.push_back(name);
    int discarded = 0;
    for (int index = 0; index < tileCount(); ++index) {
        Tile& tile = tiles_[size_t(index)];
        if (tile.claimedBy != peer) continue;
        if (tile.stage != Stage::kDone && tile.stage != Stage::kChecking) continue;
        orders_.push_back({Order::Kind::kDiscard, peer, farm::TileKey{renderId_, index, 0}});
        if (tile.stage == Stage::kDone) --done_;
        const std::vector<Copy> checks = std::move(tile.copies);
        tile.copies.clear();
        for (const Copy& copy : checks) Cancel(index, copy, "it checks a liar's result");
        std::erase(checks_, index);
        tile.claimedBy.clear();
        tile.checker.clear();
        tile.ownPending = false;  // a stale own result is dropped (WantsOwnResult)
        Requeue(index);
        ++discarded;
    }
    counters_.tilesDiscarded += discarded;
    spdlog::warn(
        "farm: render {}: worker {} lied: the {} other tiles whose result it sent "
        "are discarded and rendered again",
        farm::ShortRenderId(renderId_), name, discarded);
}

Status TileBook::Fail(const std::string& peer, const farm::TileKey& key,
                      const std::string& message) {
    Tile* tile = Find(key);
    RAYFARM_CHECK(tile && FindCopy(*tile, peer, key.attempt));
    TakeOff(*Find(peer), key.tileIndex);
    std::erase_if(tile->copies,
                  [&](const Copy& c) { return c.peer == peer && c.attempt == key.attempt; });
    spdlog::warn("farm: render {}: worker {}: tile {} attempt {} failed: {}",
                 farm::ShortRenderId(renderId_), NameOf(peer), key.tileIndex, key.attempt, message);
    return RecordFailure(key.tileIndex, peer, message);
}

void TileBook::Reject(const std::string& peer, const farm::TileKey& key,
                      const std::string& reason) {
    Tile* tile = Find(key);
    RAYFARM_CHECK(tile && FindCopy(*tile, peer, key.attempt));
    ++counters_.resultsRejected;
    Block(peer, "its result for tile " + std::to_string(key.tileIndex) + " attempt " +
                    std::to_string(key.attempt) + " was rejected: " + reason);
}

void TileBook::Block(const std::string& peer, const std::string& why) {
    WorkerBook* worker = Find(peer);
    if (!worker) return;
    // No cancel: it cannot or will not do them. Whatever it answers for them is dropped, but
    // brings its credit back, for other jobs.
    for (int index : worker->inFlight) {
        const Copy* copy = FindCopy(tiles_[size_t(index)], peer, -1);
        if (copy) credit_.Owe(peer, farm::TileKey{renderId_, index, copy->attempt});
    }
    VoidCopies(peer, *worker);
    worker->blocked = true;
    spdlog::warn("farm: render {}: worker {} is blocked for the rest of the render: {}",
                 farm::ShortRenderId(renderId_), worker->name, why);
}

Status TileBook::ExpireDeadlines() {
    if (rules_.tileTimeoutSeconds > 0) return ExpireAtTimeout();
    ExpireAtDefaultDeadline();
    return Status::Ok();
}

Status TileBook::ExpireAtTimeout() {
    const auto now = now_();
    for (int index = 0; index < tileCount(); ++index) {
        Tile& tile = tiles_[size_t(index)];
        if (tile.stage != Stage::kOut && tile.stage != Stage::kChecking) continue;
        std::vector<Copy> expired;
        std::erase_if(tile.copies, [&](const Copy& c) {
            const bool late = net::SecondsBetween(c.dealt, now) > rules_.tileTimeoutSeconds;
            if (late) expired.push_back(c);
            return late;
        });
        for (const Copy& copy : expired) {
            char message[96];
            std::snprintf(message, sizeof message, "no result within the %g s tile deadline",
                          rules_.tileTimeoutSeconds);
            ++counters_.tilesTimedOut;
            spdlog::warn("farm: render {}: worker {}: tile {} attempt {}: {}",
                         farm::ShortRenderId(renderId_), NameOf(copy.peer), index, copy.attempt,
                         message);
            Cancel(index, copy, "past its deadline");
            RAYFARM_RETURN_IF_ERROR(RecordFailure(index, copy.peer, message, true));
        }
    }
    return Status::Ok();
}

void TileBook::ExpireAtDefaultDeadline() {
    const auto now = now_();
    for (int index = 0; index < tileCount(); ++index) {
        Tile& tile = tiles_[size_t(index)];
        if (tile.stage != Stage::kOut && tile.stage != Stage::kChecking) continue;
        const double deadline = DefaultDeadlineSeconds(tile);
        std::vector<Copy> expired;
        std::erase_if(tile.copies, [&](const Copy& c) {
            const bool late = net::SecondsBetween(c.dealt, now) > deadline;
            if (late) expired.push_back(c);
            return late;
        });
        if (expired.empty()) continue;
        ++tile.expiries;
        // Measured against the farm's own pace only once it has one.
        const bool measured = !latencies_.empty();
        for (const Copy& copy : expired) {
            ++counters_.tilesTimedOut;
            spdlog::warn(
                "farm: render {}: worker {}: tile {} attempt {}: no result within the "
                "{:.1f} s default deadline; dealt again",
                farm::ShortRenderId(renderId_), NameOf(copy.peer), index, copy.attempt, deadline);
            Cancel(index, copy, "past the default deadline");
            if (measured) Strike(copy.peer);
        }
        if (tile.copies.empty()) Redeal(index);
    }
}

double TileBook::DefaultDeadlineSeconds(const Tile& tile) {
    const double base = std::max(rules_.defaultDeadlineFloorSeconds,
                                 rules_.defaultDeadlineMedianMultiple * MedianLatency());
    return std::ldexp(base, std::min(tile.expiries, 30));
}

void TileBook::DealPending(const std::string& peer) {
    const int index = PickTile(peer);
    RAYFARM_CHECK(index >= 0);
    pending_.erase(std::find(pending_.begin(), pending_.end(), index));
    DealCopy(index, peer, false);
}

void TileBook::CancelAll(const std::string& why) {
    for (int index = 0; index < tileCount(); ++index) {
        Tile& tile = tiles_[size_t(index)];
        const std::vector<Copy> copies = std::move(tile.copies);
        tile.copies.clear();
        for (const Copy& copy : copies) Cancel(index, copy, why);
        tile.ownPending = false;  // its own render, if any, is stale (WantsOwnResult)
    }
    pending_.clear();
    checks_.clear();
}

bool TileBook::Blocked(const std::string& peer) const {
    auto it = workers_.find(peer);
    return it != workers_.end() && it->second.blocked;
}

bool TileBook::Serves(const std::string& peer) const {
    auto it = workers_.find(peer);
    return it != workers_.end() && !it->second.blocked;
}

int TileBook::InFlight(const std::string& peer) const {
    auto it = workers_.find(peer);
    return it == workers_.end() ? 0 : int(it->second.inFlight.size());
}

int TileBook::UsableWorkers() const {
    return int(std::count_if(workers_.begin(), workers_.end(),
                             [](const auto& entry) { return !entry.second.blocked; }));
}

TileBook::Tile* TileBook::Find(const farm::TileKey& key) {
    return const_cast<Tile*>(std::as_const(*this).Find(key));
}

const TileBook::Tile* TileBook::Find(const farm::TileKey& key) const {
    if (key.renderId != renderId_ || key.tileIndex < 0 || key.tileIndex >= tileCount()) {
        return nullptr;
    }
    return &tiles_[size_t(key.tileIndex)];
}

TileBook::WorkerBook* TileBook::Find(const std::string& peer) {
    auto it = workers_.find(peer);
    return it == workers_.end() ? nullptr : &it->second;
}

const TileBook::Copy* TileBook::FindCopy(const Tile& tile, const std::string& peer,
                                         int attempt) const {
    // attempt -1: whatever copy `peer` holds (a worker holds at most one copy of a tile).
    for (const Copy& copy : tile.copies) {
        if (copy.peer == peer && (copy.attempt == attempt || attempt < 0)) return &copy;
    }
    return nullptr;
}

int TileBook::PickTile(const std::string& peer) const {
    // The first pending tile that did not just fail on this worker: a failed tile is retried
    // elsewhere whenever there is an elsewhere.
    if (UsableWorkers() <= 1) return pending_.empty() ? -1 : pending_.front();
    for (int index : pending_) {
        if (tiles_[size_t(index)].lastFailedPeer != peer) return index;
    }
    return -1;
}

double TileBook::MedianLatency() {
    if (!latencies_.empty() && latencies_.size() != medianOf_) {
        std::vector<double> sorted = latencies_;
        auto middle = sorted.begin() + std::ptrdiff_t(sorted.size() / 2);
        std::nth_element(sorted.begin(), middle, sorted.end());
        medianLatency_ = *middle;
        medianOf_ = latencies_.size();
    }
    return medianLatency_;
}

double TileBook::BackupThresholdSeconds() {
    return std::max(rules_.speculateAfterSeconds, rules_.speculateMedianMultiple * MedianLatency());
}

int TileBook::OldestStraggler(const std::string& peer, double threshold) const {
    // The oldest lone copy is the likeliest to be stuck, and holds up the end the longest.
    const auto now = now_();
    int oldest = -1;
    double oldestAge = threshold;
    for (int index = 0; index < tileCount(); ++index) {
        const Tile& t = tiles_[size_t(index)];
        if (t.stage != Stage::kOut || t.copies.size() != 1 || t.copies[0].peer == peer) continue;
        const double age = net::SecondsBetween(t.copies[0].dealt, now);
        if (age >= oldestAge) {
            oldest = index;
            oldestAge = age;
        }
    }
    return oldest;
}

int TileBook::BackupFor(const std::string& peer) {
    if (!rules_.speculate) return -1;
    return OldestStraggler(peer, BackupThresholdSeconds());
}

void TileBook::DealBackup(int index, const std::string& peer) {
    const Copy& original = tiles_[size_t(index)].copies[0];
    spdlog::info(
        "farm: render {}: tile {} attempt {} out on worker {} for {:.1f} s (backup after "
        "{:.1f} s): backup copy to worker {}",
        farm::ShortRenderId(renderId_), index, original.attempt, NameOf(original.peer),
        net::SecondsBetween(original.dealt, now_()), BackupThresholdSeconds(), NameOf(peer));
    ++counters_.backupCopies;
    DealCopy(index, peer, true);
}

void TileBook::DealCopy(int index, const std::string& peer, bool backup) {
    Tile& tile = tiles_[size_t(index)];
    WorkerBook& worker = *Find(peer);
    if (tile.stage == Stage::kPending) tile.stage = Stage::kOut;
    tile.attempts += 1;
    tile.copies.push_back({peer, tile.attempts, now_(), backup});
    credit_.Spend(peer);
    worker.inFlight.push_back(index);
    ++copiesOut_;
    orders_.push_back({Order::Kind::kDeal, peer, farm::TileKey{renderId_, index, tile.attempts}});
}

void TileBook::Cancel(int index, const Copy& copy, const std::string& why) {
    WorkerBook* holder = Find(copy.peer);
    if (!holder) return;
    TakeOff(*holder, index);
    credit_.Owe(copy.peer, farm::TileKey{renderId_, index, copy.attempt});
    spdlog::info("farm: render {}: worker {}: tile {} attempt {} cancelled: {}",
                 farm::ShortRenderId(renderId_), holder->name, index, copy.attempt, why);
    orders_.push_back(
        {Order::Kind::kCancel, copy.peer, farm::TileKey{renderId_, index, copy.attempt}});
}

Status TileBook::RecordFailure(int index, const std::string& peer, const std::string& message,
                               bool observed) {
    Tile& tile = tiles_[size_t(index)];
    ++counters_.tileFailures;
    ++tile.failures;
    if (observed) ++tile.timeouts;
    if (Find(peer)) {
        tile.lastFailedPeer = peer;
        if (std::find(tile.failedOn.begin(), tile.failedOn.end(), peer) == tile.failedOn.end()) {
            tile.failedOn.push_back(peer);
        }
    }
    // One peer's word is not enough to end the render: a hostile one would say it at once.
    // Independent workers that agree are, and so is what the coordinator saw itself.
    if (int(tile.failedOn.size()) >= rules_.maxTileAttempts ||
        tile.timeouts >= rules_.maxTileAttempts) {
        return Status::Error("tile " + std::to_string(index) + " failed " +
                             std::to_string(tile.failures) + " times on " +
                             std::to_string(tile.failedOn.size()) +
                             (tile.failedOn.size() == 1 ? " worker" : " workers") +
                             "; last on worker " + NameOf(peer) + ": " + message);
    }
    // While the other copy still runs, it is the retry.
    if (tile.copies.empty()) Redeal(index);
    Strike(peer);
    return Status::Ok();
}

void TileBook::Strike(const std::string& peer) {
    WorkerBook* worker = Find(peer);
    if (!worker) return;
    ++worker->failures;
    if (worker->failures >= rules_.maxTileAttempts && !worker->blocked) {
        worker->blocked = true;
        spdlog::warn("farm: render {}: worker {} failed {} tiles; it gets no more",
                     farm::ShortRenderId(renderId_), worker->name, worker->failures);
    }
}

void TileBook::DealChecks() {
    for (auto it = checks_.begin(); it != checks_.end();) {
        const int index = *it;
        const std::string claimant = tiles_[size_t(index)].claimedBy;
        const std::string peer =
            credit_.Richest([&](const std::string& p) { return p != claimant && Serves(p); });
        if (!peer.empty()) {
            DealCopy(index, peer, false);
        } else if (!AnyUsableWorkerBut(claimant)) {
            RenderHere(index);  // only the claimant is left: the coordinator checks it
        } else {
            ++it;  // another worker will have credit soon
            continue;
        }
        it = checks_.erase(it);
    }
}

bool TileBook::AnyUsableWorkerBut(const std::string& peer) const {
    return std::any_of(workers_.begin(), workers_.end(), [&](const auto& entry) {
        return entry.first != peer && !entry.second.blocked;
    });
}

void TileBook::Redeal(int index) {
    Tile& tile = tiles_[size_t(index)];
    if (tile.stage == Stage::kOut) {
        Requeue(index);
    } else if (tile.stage == Stage::kChecking && !tile.ownPending &&
               std::find(checks_.begin(), checks_.end(), index) == checks_.end()) {
        checks_.push_back(index);
    }
}

void TileBook::Requeue(int index) {
    Tile& tile = tiles_[size_t(index)];
    tile.stage = Stage::kPending;
    tile.copies.clear();
    pending_.push_front(index);  // requeued tiles first: they hold up the end of the render
    ++counters_.tilesRequeued;
}

std::string TileBook::NameOf(const std::string& peer) const {
    if (auto it = workers_.find(peer); it != workers_.end()) return it->second.name;
    const Departed* departed = FindDeparted(peer);
    return departed ? departed->name : "(gone)";
}

}  // namespace rayfarm::coordinator
