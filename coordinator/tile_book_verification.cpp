// TileBook, the verification of results (--verify): a held result, its check on another
// worker, the coordinator's own render when the two differ, and what a caught liar costs.
#include "coordinator/tile_book.h"

#include <algorithm>

#include "common/util/check.h"
#include "common/util/log.h"

namespace rayfarm::coordinator {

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

}  // namespace rayfarm::coordinator
