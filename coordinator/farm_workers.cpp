// The Coordinator's workers over their lives: the endpoints bound and the local processes
// started (and, in a service, restarted), liveness, a local worker's exit, the timeout when no
// usable worker is left, and the release at the end.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "common/util/log.h"
#include "coordinator/farm_coordinator.h"
#include "coordinator/farm_processes.h"

namespace rayfarm::coordinator {
namespace {

// How long the socket may keep unsent Release messages at close, so remote workers hear that
// the render is over: ample on any network, short enough not to delay the exit noticeably.
constexpr int kReleaseLingerMs = 500;

}  // namespace

Status Coordinator::BindAndStartLocalWorkers() {
    if (options_.listen.empty() && options_.localWorkers <= 0) {
        return Status::Error("a farm render needs local workers or a --listen endpoint");
    }
    if (!options_.listen.empty()) {
        try {
            router_.bind(options_.listen);
        } catch (const zmq::error_t& e) {
            return Status::Error("cannot listen on " + options_.listen + ": " + e.what());
        }
        const std::string endpoint = router_.get(zmq::sockopt::last_endpoint);
        spdlog::info("farm: render {}: listening for workers on {}", Short(), endpoint);
        if (options_.onListening) options_.onListening(endpoint);
    }
    if (options_.localWorkers <= 0) return Status::Ok();
    if (privateDir_.path().empty()) {
        return Status::Error("cannot create a private folder for the local workers' endpoint in " +
                             std::filesystem::temp_directory_path().string());
    }
    const std::string endpoint = "ipc://" + privateDir_.path() + "/farm.ipc";
    try {
        router_.bind(endpoint);
    } catch (const zmq::error_t& e) {
        return Status::Error("cannot bind " + endpoint + ": " + e.what());
    }
    std::vector<std::string> args = {
        "--connect",
        endpoint,
        "--threads",
        std::to_string(std::max(1, options_.threadsPerWorker)),
        "--once",
        "--log-level",
        spdlog::get_level() <= spdlog::level::debug ? "debug" : "warn"};
    args.insert(args.end(), localWorkerCurveArgs_.begin(), localWorkerCurveArgs_.end());
    args.insert(args.end(), options_.localWorkerArgs.begin(), options_.localWorkerArgs.end());
    localWorkerArgs_ = std::move(args);
    localWorkerBinary_ =
        options_.workerBinary.empty() ? DefaultWorkerBinary() : options_.workerBinary;
    return local_.Start(options_.localWorkers, localWorkerBinary_, localWorkerArgs_);
}

void Coordinator::RestartLocalWorkers(net::Clock::time_point now) {
    const int missing = options_.localWorkers - local_.running();
    if (missing <= 0 || now < nextLocalRestart_) return;
    if (Status s = local_.Start(missing, localWorkerBinary_, localWorkerArgs_); !s.ok()) {
        // The binary went away, or fork fails: try again later, not at every turn.
        spdlog::warn("farm: service: cannot restart local workers: {}; trying again in {:.0f} s",
                     s.message(), kLocalRestartMaxSeconds);
        nextLocalRestart_ = now + std::chrono::duration_cast<net::Clock::duration>(
                                      std::chrono::duration<double>(kLocalRestartMaxSeconds));
    } else {
        spdlog::info("farm: service: restarted {} local worker(s)", missing);
    }
    sinceLocalRestart_.Restart();
}

void Coordinator::Retire(WorkerConnection& worker, const std::string& state) {
    // Its connection goes with it: a peer that is forgotten must hold no descriptor (500
    // peers that said hello and went silent would otherwise keep theirs for good).
    gate_->HangUp(worker.fd, net::Clock::now());
    Forget(worker, state);
}

void Coordinator::CloseStats(WorkerConnection& worker) {
    WorkerStats& s = worker.stats;
    s.tilesPerSecond = s.tiles / std::max(1e-9, worker.joined.Seconds());
    s.joinSeconds = worker.costs.JoinSeconds();
    s.overheadSecondsPerTile = worker.costs.OverheadSecondsPerTile(s.threads);
}

void Coordinator::Forget(WorkerConnection& worker, const std::string& state) {
    board_.Leave(worker.peer);
    worker.stats.state = state;
    CloseStats(worker);
    EmitEvent("worker", std::nullopt, worker.stats.id, state);
    retired_.push_back(worker.stats);
    // A service runs for months: it keeps only the latest that went, for its status page.
    if (service_ && retired_.size() > kRetiredKept) retired_.erase(retired_.begin());
    if (service_ && joinOrder_.size() > kRetiredKept) joinOrder_.erase(joinOrder_.begin());
    workers_.erase(worker.peer);  // `worker` dangles from here on
}

void Coordinator::CheckLiveness(net::Clock::time_point now) {
    std::vector<WorkerConnection*> dead;
    for (auto& [peer, w] : workers_) {
        if (w.liveness.Dead(now)) dead.push_back(&w);
    }
    for (WorkerConnection* w : dead) {
        spdlog::warn("farm: render {}: worker {} silent for {:.1f} s: dead; {} tiles requeued",
                     Short(), w->stats.id, w->liveness.SilentFor(now), board_.InFlight(w->peer));
        Retire(*w, "dead");
    }
}

void Coordinator::CheckLocalProcesses() {
    for (const LocalWorkers::Exit& exit : local_.Reap()) {
        const std::string how = "local worker pid " + std::to_string(exit.pid) + " " + exit.how;
        localExits_.push_back(how);
        // A local worker that dies need not wait out the heartbeat timeout.
        std::vector<WorkerConnection*> gone;
        for (auto& [peer, w] : workers_) {
            if (w.stats.local && w.stats.pid == int(exit.pid)) gone.push_back(&w);
        }
        if (gone.empty()) spdlog::warn("farm: render {}: {}", Short(), how);
        if (service_) {
            if (localExits_.size() > kWarningsKept) localExits_.erase(localExits_.begin());
            // A worker that dies young again and again (it cannot start, or a job kills it)
            // is restarted ever more slowly, so that it cannot spin a core.
            localRestartPause_ = sinceLocalRestart_.Seconds() < kLocalWorkerYoungSeconds
                                     ? std::min(2 * localRestartPause_, kLocalRestartMaxSeconds)
                                     : kLocalRestartFirstSeconds;
            nextLocalRestart_ =
                net::Clock::now() + std::chrono::duration_cast<net::Clock::duration>(
                                        std::chrono::duration<double>(localRestartPause_));
        }
        for (WorkerConnection* w : gone) {
            spdlog::warn("farm: render {}: worker {}: {}; {} tiles requeued", Short(), w->stats.id,
                         how, board_.InFlight(w->peer));
            Retire(*w, "dead");
        }
    }
}

Status Coordinator::CheckTimeout(net::Clock::time_point now) {
    // The coordinator's own renders (verification) are progress too.
    if (only_->book.UsableWorkers() > 0 || only_->book.OwnRendersPending() > 0) {
        lastUsable_ = now;
        return Status::Ok();
    }
    // Without a listen endpoint only local workers can come: once every one still running
    // has joined and been blocked, waiting cannot help.
    const bool nobodyCanCome = options_.listen.empty() &&
                               (local_.running() == 0 || int(workers_.size()) >= local_.running());
    if (!nobodyCanCome && net::SecondsBetween(lastUsable_, now) <= options_.workerTimeoutSeconds) {
        return Status::Ok();
    }
    return Status::Error(NoWorkerMessage());
}

std::string Coordinator::NoWorkerMessage() const {
    std::string message = joinOrder_.empty() ? "no rayfarm-worker joined" : "no usable worker left";
    if (options_.listen.empty() && local_.running() == 0) {
        message += " (every local worker has exited and nothing listens for remote ones)";
    } else if (options_.listen.empty() && !workers_.empty()) {
        message += " (every local worker is blocked and nothing listens for remote ones)";
    } else {
        char seconds[32];
        std::snprintf(seconds, sizeof seconds, "%g", options_.workerTimeoutSeconds);
        message += std::string(" within ") + seconds + " s";
    }
    message += "; " + std::to_string(only_->assembler.tilesDone()) + " of " +
               std::to_string(only_->layout.tileCount()) + " tiles done";
    for (const std::string& r : refusals_) message += "; refused: " + r;
    for (const std::string& b : only_->blockReasons) message += "; blocked: " + b;
    for (const std::string& r : revoked_) message += "; revoked: " + r;
    if (authenticator_ && authenticator_->refused() > 0) {
        message += "; " + std::to_string(authenticator_->refused()) +
                   " connection(s) refused by the CURVE authenticator (the log names their keys)";
    }
    for (const std::string& e : localExits_) message += "; " + e;
    if (!options_.listen.empty() && joinOrder_.empty() && refusals_.empty()) {
        message += "; start workers with: rayfarm-worker --connect tcp://THIS_HOST:PORT";
    }
    return message;
}

void Coordinator::ReleaseAll() {
    proto::Envelope release;
    release.mutable_release()->set_render_id(only_ ? only_->renderId : 0);
    for (auto& [peer, w] : workers_) SendTo(peer, release);
    router_.set(zmq::sockopt::linger, kReleaseLingerMs);
}

std::vector<pid_t> Coordinator::ReleasedLocalWorkers() const {
    std::vector<pid_t> pids;
    for (const auto& [peer, w] : workers_) {
        if (w.stats.local) pids.push_back(pid_t(w.stats.pid));
    }
    return pids;
}

}  // namespace rayfarm::coordinator
