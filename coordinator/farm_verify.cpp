#include "common/farm/convert.h"
#include "common/util/log.h"
#include "coordinator/farm_coordinator.h"
#include "coordinator/farm_journal.h"
#include "coordinator/verify.h"

// What the coordinator does with the TileBook's verdicts (--verify): results held until a
// second opinion agrees, the coordinator's own renders that judge a mismatch, and a liar's
// tiles taken back out of the image and the journal. The book decides; this only carries out.

namespace rayfarm::coordinator {

void Coordinator::TakeResult(Verdict verdict, const farm::TileKey& key, render::TileResult result,
                             const proto::TileResult& message) {
    const int index = key.tileIndex;
    switch (verdict) {
        case Verdict::kIntoImage:
            IntoImage(result, message);
            return;
        case Verdict::kHold:
            held_[index] = HeldResult{key, std::move(result), std::nullopt};
            return;
        case Verdict::kCompare: {
            auto held = held_.find(index);
            RAYFARM_CHECK(held != held_.end());  // the book compares only what it held
            if (!SameTileBytes(held->second.claim, result)) {
                held->second.check = std::move(result);
                book_.Checked(index, false);
                return;
            }
            book_.Checked(index, true);
            proto::TileResult claim;
            farm::ToProto(held->second.claim, held->second.key, &claim);
            IntoImage(held->second.claim, claim);
            held_.erase(held);
            return;
        }
    }
}

void Coordinator::IntoImage(const render::TileResult& result, const proto::TileResult& message) {
    // Shapes were checked before the book accepted the result (or it is our own render).
    RAYFARM_CHECK(assembler_.Add(result).ok());
    Journal(TileRecord(message));
}

Status Coordinator::CollectOwnResults() {
    if (!ownRenderer_.started()) return Status::Ok();
    Expected<std::vector<OwnRenderer::Rendered>> rendered = ownRenderer_.Take();
    if (!rendered.ok()) return rendered.status();
    for (const OwnRenderer::Rendered& own : *rendered) {
        // Stale: the held result it was to judge was a liar's, discarded meanwhile.
        if (!book_.WantsOwnResult(own.tileIndex)) continue;
        auto held = held_.find(own.tileIndex);
        RAYFARM_CHECK(held != held_.end());
        const bool claimMatches = SameTileBytes(own.result, held->second.claim);
        const bool checkMatches =
            held->second.check && SameTileBytes(own.result, *held->second.check);
        held_.erase(held);
        book_.Judge(own.tileIndex, claimMatches, checkMatches);
        proto::TileResult message;
        farm::ToProto(own.result, farm::TileKey{renderId_, own.tileIndex, 0}, &message);
        IntoImage(own.result, message);
    }
    // A liar's tiles leave the image before anything can take the image as complete.
    SendOrders();
    return Status::Ok();
}

void Coordinator::Discard(const Order& order) {
    const int index = order.key.tileIndex;
    if (WorkerConnection* liar = Find(order.peer)) liar->stats.tiles -= 1;
    if (held_.erase(index) > 0) return;  // held, never in the image nor the journal
    if (!assembler_.HasTile(index)) return;
    assembler_.Remove(index);
    Journal(DiscardRecord(index));
}

void Coordinator::LogVerification() const {
    if (options_.verifyFraction <= 0) return;
    const TileBook::Counters& c = book_.counters();
    std::string liars;
    for (const std::string& name : c.liars) liars += ", worker " + name + " blocked";
    spdlog::info(
        "farm: render {}: verify: {} tiles checked, {} mismatches{}, {} tiles "
        "re-rendered; the coordinator rendered {} tiles itself",
        Short(), c.tilesChecked, c.mismatches, liars, c.tilesDiscarded, c.ownRenders);
}

}  // namespace rayfarm::coordinator
