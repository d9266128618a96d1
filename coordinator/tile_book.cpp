// TileBook: workers joining and leaving, their answers (accepted, failed, rejected, blocked),
// failures counted against tiles and workers, and the lookups the other parts share.
#include "coordinator/tile_book.h"

#include <algorithm>
#include <utility>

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

bool TileBook::AnyUsableWorkerBut(const std::string& peer) const {
    return std::any_of(workers_.begin(), workers_.end(), [&](const auto& entry) {
        return entry.first != peer && !entry.second.blocked;
    });
}

std::string TileBook::NameOf(const std::string& peer) const {
    if (auto it = workers_.find(peer); it != workers_.end()) return it->second.name;
    const Departed* departed = FindDeparted(peer);
    return departed ? departed->name : "(gone)";
}

}  // namespace rayfarm::coordinator
