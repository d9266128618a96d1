#include "common/farm/convert.h"
#include "common/util/log.h"
#include "coordinator/farm_coordinator.h"
#include "coordinator/farm_journal.h"
#include "coordinator/verify.h"

// What the coordinator does with the TileBook's verdicts (--verify): results held until a
// second opinion agrees, the coordinator's own renders that judge a mismatch, and a liar's
// tiles taken back out of the image and the journal. The book decides; this only carries out.

namespace rayfarm::coordinator {

void Coordinator::TakeResult(RenderJob& job, Verdict verdict, const farm::TileKey& key,
                             render::TileResult result, const proto::TileResult& message,
                             const std::string& worker) {
    const int index = key.tileIndex;
    switch (verdict) {
        case Verdict::kIntoImage:
            IntoImage(job, result, message, worker);
            return;
        case Verdict::kHold:
            job.held[index] = RenderJob::HeldResult{key, std::move(result), std::nullopt};
            return;
        case Verdict::kCompare: {
            auto held = job.held.find(index);
            RAYFARM_CHECK(held != job.held.end());  // the book compares only what it held
            if (!SameTileBytes(held->second.claim, result)) {
                held->second.check = std::move(result);
                job.book.Checked(index, false);
                return;
            }
            job.book.Checked(index, true);
            proto::TileResult claim;
            farm::ToProto(held->second.claim, held->second.key, &claim);
            IntoImage(job, held->second.claim, claim, worker);
            job.held.erase(held);
            return;
        }
    }
}

void Coordinator::IntoImage(RenderJob& job, const render::TileResult& result,
                            const proto::TileResult& message, const std::string& worker) {
    // Shapes were checked before the book accepted the result (or it is our own render).
    RAYFARM_CHECK(job.assembler.Add(result).ok());
    Journal(job, TileRecord(message));
    Record(job, result.tileIndex, message, worker);
}

Status Coordinator::CollectOwnResults() {
    for (auto& [id, job] : jobs_) RAYFARM_RETURN_IF_ERROR(CollectOwnResults(*job));
    // A liar's tiles leave the image before anything can take the image as complete.
    SendOrders();
    return Status::Ok();
}

Status Coordinator::CollectOwnResults(RenderJob& job) {
    if (!job.ownRenderer.started()) return Status::Ok();
    Expected<std::vector<OwnRenderer::Rendered>> rendered = job.ownRenderer.Take();
    if (!rendered.ok()) return rendered.status();
    for (const OwnRenderer::Rendered& own : *rendered) {
        // Stale: the held result it was to judge was a liar's, discarded meanwhile.
        if (!job.book.WantsOwnResult(own.tileIndex)) continue;
        auto held = job.held.find(own.tileIndex);
        RAYFARM_CHECK(held != job.held.end());
        const bool claimMatches = SameTileBytes(own.result, held->second.claim);
        const bool checkMatches =
            held->second.check && SameTileBytes(own.result, *held->second.check);
        job.held.erase(held);
        job.book.Judge(own.tileIndex, claimMatches, checkMatches);
        proto::TileResult message;
        farm::ToProto(own.result, farm::TileKey{job.renderId, own.tileIndex, 0}, &message);
        IntoImage(job, own.result, message, "coordinator");
    }
    return Status::Ok();
}

void Coordinator::Discard(const Order& order) {
    RenderJob* job = FindJob(order.key.renderId);
    if (!job) return;
    const int index = order.key.tileIndex;
    if (WorkerConnection* liar = Find(order.peer)) liar->stats.tiles -= 1;
    if (job->held.erase(index) > 0) return;  // held, never in the image nor the journal
    if (!job->assembler.HasTile(index)) return;
    job->assembler.Remove(index);
    Journal(*job, DiscardRecord(index));
    Unrecord(*job, index);
}

void Coordinator::LogVerification(const RenderJob& job) const {
    if (options_.verifyFraction <= 0) return;
    const TileBook::Counters& c = job.book.counters();
    std::string liars;
    for (const std::string& name : c.liars) liars += ", worker " + name + " blocked";
    spdlog::info(
        "farm: render {}: verify: {} tiles checked, {} mismatches{}, {} tiles "
        "re-rendered; the coordinator rendered {} tiles itself",
        job.Short(), c.tilesChecked, c.mismatches, liars, c.tilesDiscarded, c.ownRenders);
}

}  // namespace rayfarm::coordinator
