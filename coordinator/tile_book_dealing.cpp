// TileBook, dealing: which pending tile goes next, a copy dealt or cancelled, a tile back in
// the queue.
#include "coordinator/tile_book.h"

#include <algorithm>

#include "common/util/check.h"
#include "common/util/log.h"

namespace rayfarm::coordinator {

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

int TileBook::PickTile(const std::string& peer) const {
    // The first pending tile that did not just fail on this worker: a failed tile is retried
    // elsewhere whenever there is an elsewhere.
    if (UsableWorkers() <= 1) return pending_.empty() ? -1 : pending_.front();
    for (int index : pending_) {
        if (tiles_[size_t(index)].lastFailedPeer != peer) return index;
    }
    return -1;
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

}  // namespace rayfarm::coordinator
