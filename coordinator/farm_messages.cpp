#include <unistd.h>

#include <algorithm>

#include "common/farm/convert.h"
#include "common/farm/peer_text.h"
#include "common/farm/protocol.h"
#include "common/util/log.h"
#include "coordinator/farm_coordinator.h"
#include "coordinator/farm_hello.h"

// How the coordinator answers each message a worker sends. Every byte from the network is
// hostile: a malformed or unexpected message is logged and answered, never fatal; only a
// bundle that cannot be loaded, or a tile that keeps failing, ends the render.

namespace rayfarm::coordinator {
namespace {

// A sender that is not (or no longer) a worker, for a log line: the key it was admitted with
// under CURVE, which is all the coordinator knows of it that the peer did not choose.
std::string UnknownPeer(const net::Incoming& incoming) {
    if (incoming.authenticatedName.empty()) return "an unknown peer";
    return "an unknown peer of key " + incoming.authenticatedName;
}

proto::Envelope ProtocolError(const std::string& message, bool reconnect = false) {
    proto::Envelope error;
    error.mutable_protocol_error()->set_message(message);
    error.mutable_protocol_error()->set_reconnect(reconnect);
    return error;
}

}  // namespace

bool Coordinator::PeerTroubleLineAllowed() {
    uint64_t heldBack = 0;
    if (!peerTroubleLines_.Allow(net::Clock::now(), &heldBack)) return false;
    if (heldBack > 0) {
        spdlog::warn("farm: render {}: {} more lines about peers' bad messages held back", Short(),
                     heldBack);
    }
    return true;
}

void Coordinator::HandleMessage(const net::Incoming& incoming) {
    // CURVE and the authenticator let no byte of an unadmitted peer through; this only
    // guards that promise.
    if (authenticator_ && incoming.authenticatedName.empty()) return;
    // A revoked worker's connection stays open (a ROUTER cannot close one), but it is heard
    // no more: no result, credit or hello of it counts.
    if (revokedPeers_.count(incoming.peer) != 0) return;
    // What came on a connection the gate closed (silent too long, or one too many) is not
    // answered: the peer is gone, or soon will be.
    if (gate_->Closed(incoming.sourceFd, net::Clock::now())) {
        ++closedConnectionMessages_;
        return;
    }
    WorkerConnection* worker = Find(incoming.peer);
    if (!incoming.status.ok()) {
        if (PeerTroubleLineAllowed()) {
            spdlog::warn("farm: render {}: worker {}: {}", Short(),
                         worker ? worker->stats.id : UnknownPeer(incoming),
                         incoming.status.message());
        }
        SendTo(incoming.peer, ProtocolError(incoming.status.message()));
        if (worker) worker->liveness.Heard(net::Clock::now());
        return;
    }
    const proto::Envelope& e = incoming.envelope;
    if (e.has_hello()) {
        HandleHello(incoming);
        // Accepted: its connection is a worker's now, no longer on the gate's clock.
        if (Find(incoming.peer)) gate_->Introduced(incoming.sourceFd, net::Clock::now());
        return;
    }
    if (!worker) {
        // A worker we declared dead, or one from before a coordinator restart: it must say
        // hello again (on a fresh connection) before it gets work.
        if (e.has_goodbye() || e.has_protocol_error()) return;
        spdlog::debug("farm: render {}: {} from {}; asking it to reconnect", Short(),
                      net::BodyName(e), UnknownPeer(incoming));
        SendTo(incoming.peer, ProtocolError("unknown worker: say hello again", true));
        return;
    }
    worker->liveness.Heard(net::Clock::now());
    HandleBody(*worker, e);
}

void Coordinator::HandleBody(WorkerConnection& worker, const proto::Envelope& e) {
    Status status = Status::Ok();
    switch (e.body_case()) {
        case proto::Envelope::kHeartbeat:
            break;
        case proto::Envelope::kCredit:
            HandleCredit(worker, e.credit().count());
            break;
        case proto::Envelope::kBundleRequest:
            HandleBundleRequest(worker, e.bundle_request().hash());
            break;
        case proto::Envelope::kTileResult:
            status = HandleResult(worker, e.tile_result());
            break;
        case proto::Envelope::kTileFailed:
            status = HandleFailure(worker, e.tile_failed());
            break;
        case proto::Envelope::kGoodbye:
            spdlog::info("farm: render {}: worker {} leaves ({}); {} tiles go back to the queue",
                         Short(), worker.stats.id, farm::PeerText(e.goodbye().reason()),
                         board_.InFlight(worker.peer));
            Retire(worker, "left");
            break;
        case proto::Envelope::kProtocolError:
            if (!PeerTroubleLineAllowed()) break;
            spdlog::warn("farm: render {}: worker {} reports: {}", Short(), worker.stats.id,
                         farm::PeerText(e.protocol_error().message()));
            break;
        default:
            if (PeerTroubleLineAllowed()) {
                spdlog::warn("farm: render {}: worker {}: unexpected {}; ignored", Short(),
                             worker.stats.id, net::BodyName(e));
            }
            SendTo(worker.peer, ProtocolError(std::string("unexpected ") + net::BodyName(e)));
            break;
    }
    if (!status.ok()) fatal_ = status;
}

void Coordinator::HandleCredit(WorkerConnection& worker, int count) {
    if (!board_.Credit(worker.peer, count) && PeerTroubleLineAllowed()) {
        spdlog::warn("farm: render {}: worker {}: credit of {} ignored", Short(), worker.stats.id,
                     count);
    }
}

void Coordinator::HandleBundleRequest(WorkerConnection& worker, const std::string& hash) {
    const RenderJob* job = JobWithBundle(hash);
    if (!job) {
        SendTo(worker.peer, ProtocolError("no scene bundle " + farm::PeerText(hash)));
        return;
    }
    spdlog::info("farm: render {}: sending scene bundle {} to worker {}", job->Short(),
                 job->bundleHash, worker.stats.id);
    SendTo(worker.peer, job->bundleMessage);
    ++bundlesSent_;
}

bool Coordinator::IsOwnLocalWorker(const proto::Hello& hello) const {
    if (hello.host() != farm::HostName() || !local_.Owns(pid_t(hello.pid()))) return false;
    // Any peer can claim one of our pids; only the first to do so is taken for it.
    for (const auto& [peer, w] : workers_) {
        if (w.stats.local && w.stats.pid == hello.pid()) return false;
    }
    return true;
}

bool Coordinator::RefusedAsFull(const net::Incoming& incoming) {
    size_t remote = 0;
    for (const auto& [peer, w] : workers_) remote += w.stats.local ? 0 : 1;
    if (remote < fileBudget_.workers) return false;
    // The connection stays one still to introduce itself, which the gate closes within
    // seconds, after the refusal has gone out.
    ++refusedFull_;
    if (PeerTroubleLineAllowed()) {
        spdlog::warn(
            "farm: render {}: refused {}: the farm is full ({} workers, as many as its limit "
            "of {} open files allows)",
            Short(), UnknownPeer(incoming), remote, fileBudget_.limit);
    }
    proto::Envelope refused;
    refused.mutable_refused()->set_reason(
        "the farm is full: " + std::to_string(remote) +
        " workers, as many as the coordinator's limit of open files allows");
    SendTo(incoming.peer, refused);
    return true;
}

void Coordinator::HandleHello(const net::Incoming& incoming) {
    const std::string& peer = incoming.peer;
    const std::string& keyName = incoming.authenticatedName;
    const proto::Hello& hello = incoming.envelope.hello();
    if (const std::string reason = RefusalOf(hello); !reason.empty()) {
        if (PeerTroubleLineAllowed()) {
            spdlog::error("farm: render {}: refused {}: {}", Short(), UnknownPeer(incoming),
                          reason);
        }
        // The first few say what went wrong; a flood of them would only grow the error.
        if (refusals_.size() < kRefusalsKept) refusals_.push_back(reason);
        proto::Envelope refused;
        refused.mutable_refused()->set_reason(reason);
        SendTo(peer, refused);
        return;
    }
    // The same connection saying hello twice: start it over, on the connection it is on.
    WorkerConnection* existing = Find(peer);
    if (existing) Forget(*existing, "left");
    const bool local = IsOwnLocalWorker(hello);
    if (!existing && !local && RefusedAsFull(incoming)) return;
    const auto now = net::Clock::now();
    WorkerConnection w{peer,
                       keyName,
                       incoming.authenticatedKey,
                       {},
                       net::Liveness(options_.deadAfterSeconds, now),
                       net::HeartbeatTimer(options_.heartbeatSeconds, now),
                       {}};
    // Under CURVE a worker is known by its key's NAME, never by what it says in its hello.
    w.stats.id = (keyName.empty() ? "" : keyName + "/") + "w" + std::to_string(nextWorkerNumber_++);
    w.fd = incoming.sourceFd;
    w.stats.host = farm::PeerText(hello.host());
    w.stats.pid = hello.pid();
    w.stats.threads = hello.threads();
    w.stats.local = local;
    w.stats.state = "working";
    for (const std::string& warning : DifferencesOf(w.stats.id, hello)) {
        spdlog::warn("farm: render {}: {}", Short(), warning);
        if (warnings_.size() < kWarningsKept) warnings_.push_back(warning);
    }
    spdlog::info("farm: render {}: worker {} joined from {} ({} threads{})", Short(), w.stats.id,
                 WhereFrom(hello), hello.threads(), w.stats.local ? ", local" : "");
    joinOrder_.push_back(w.stats.id);
    board_.Join(peer, w.stats.id);
    EmitEvent("worker", std::nullopt, w.stats.id, "joined");

    proto::Envelope welcome;
    proto::Welcome* m = welcome.mutable_welcome();
    m->set_worker_id(w.stats.id);
    m->set_protocol_version(farm::kProtocolVersion);
    m->set_build_id(farm::BuildId());
    m->set_heartbeat_seconds(options_.heartbeatSeconds);
    m->set_dead_after_seconds(options_.deadAfterSeconds);
    m->set_credits_per_thread(std::max(1, options_.creditsPerWorker));
    workers_.insert_or_assign(peer, std::move(w));
    SendTo(peer, welcome);
}

Status Coordinator::HandleResult(WorkerConnection& worker, const proto::TileResult& message) {
    const farm::TileKey key = farm::FromProto(message.key());
    RenderJob* job = FindJob(key.renderId);
    if (!board_.Answer(worker.peer, key) || !job) {
        spdlog::debug("farm: render {}: worker {}: late result for tile {} attempt {} dropped",
                      Short(), worker.stats.id, key.tileIndex, key.attempt);
        return Status::Ok();
    }
    Expected<render::TileResult> result = farm::FromProto(message);
    Status status = result.ok() ? job->resultCheck->Check(*result, key.tileIndex) : result.status();
    if (status.ok()) status = job->assembler.CheckShape(*result);
    if (!status.ok()) {
        // Forged or broken: the tile is fine, the peer is not. Nothing of it reaches the image.
        spdlog::warn("farm: render {}: worker {}: result for tile {} attempt {} rejected: {}",
                     Short(), worker.stats.id, key.tileIndex, key.attempt,
                     farm::PeerText(status.message()));
        board_.Reject(worker.peer, key, farm::PeerText(status.message()));
        return Status::Ok();
    }
    const Verdict verdict = board_.Accept(worker.peer, key);
    if (verdict != Verdict::kCompare) {  // a check is no tile of its own
        worker.stats.tiles += 1;
        worker.costs.NoteResult(worker.joined.Seconds(), result->seconds);
    }
    worker.stats.rays += result->rays;
    worker.stats.busySeconds += result->seconds;
    TakeResult(*job, verdict, key, std::move(*result), message, worker.stats.id);
    spdlog::trace("farm: render {}: worker {}: tile {} attempt {} done", Short(), worker.stats.id,
                  key.tileIndex, key.attempt);
    return Status::Ok();
}

Status Coordinator::HandleFailure(WorkerConnection& worker, const proto::TileFailed& failed) {
    const farm::TileKey key = farm::FromProto(failed.key());
    const bool held = board_.Answer(worker.peer, key);
    const std::string message = farm::PeerText(failed.message());
    if (RenderJob* job = FindJob(key.renderId); failed.bundle_error() && job) {
        return BundleError(worker, *job, message);
    }
    if (!held) {
        spdlog::debug("farm: render {}: worker {}: stale failure of tile {} attempt {} ignored",
                      Short(), worker.stats.id, key.tileIndex, key.attempt);
        return Status::Ok();
    }
    Status failure = board_.Fail(worker.peer, key, message);
    if (!failure.ok() && service_) {
        // That job fails; a service goes on with the others.
        failedReasons_[key.renderId] = failure.message();
        return Status::Ok();
    }
    return failure;
}

Status Coordinator::BundleError(WorkerConnection& worker, RenderJob& job,
                                const std::string& message) {
    // The bundle is the same bytes everywhere, so no other worker should do better; but one
    // peer's word would let any peer end the render. That worker gets no more work, and the
    // render fails when independent workers agree (or no other worker can come).
    const std::string claim = "worker " + worker.stats.id + " on " +
                              farm::PeerText(worker.stats.host) +
                              " cannot load the scene: " + message;
    if (std::find(job.bundleErrorPeers.begin(), job.bundleErrorPeers.end(), worker.peer) ==
        job.bundleErrorPeers.end()) {
        job.bundleErrorPeers.push_back(worker.peer);
        job.blockReasons.push_back(claim);
    }
    job.book.Block(worker.peer, "it cannot load the scene: " + message);
    if (int(job.bundleErrorPeers.size()) >= kBundleErrorAgreement) {
        std::string all;
        for (const std::string& reason : job.blockReasons) {
            all += (all.empty() ? "" : "; ") + reason;
        }
        // One job's scene fails that job; the service goes on with the others.
        if (service_) {
            board_.Cancel(job.renderId, all);
            failedReasons_[job.renderId] = all;
            return Status::Ok();
        }
        return Status::Error(all);
    }
    return Status::Ok();
}

}  // namespace rayfarm::coordinator
