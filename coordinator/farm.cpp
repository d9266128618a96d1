#include "coordinator/farm.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <vector>

#include "common/farm/convert.h"
#include "common/farm/message_size.h"
#include "common/render/tile_order.h"
#include "common/scene/load_scene.h"
#include "common/util/log.h"
#include "coordinator/farm_coordinator.h"
#include "coordinator/farm_journal.h"
#include "coordinator/reload_signal.h"
#include "coordinator/stop_signals.h"

namespace rayfarm::coordinator {
namespace {

// How long the loop sleeps when nothing arrives: heartbeats, liveness and deadlines are checked
// this often, so it is short against the 1 s heartbeat, and long enough to cost no CPU.
constexpr std::chrono::milliseconds kPollInterval(50);
// Messages handled before the timers are looked at again, so heartbeats and liveness keep up
// under a flood of results (256 results take a few milliseconds to assemble).
constexpr int kMaxMessagesPerPoll = 256;
// "A few times a second": a progress bar that moves smoothly without costing the loop.
constexpr double kProgressIntervalSeconds = 0.25;
// A kill -9 loses nothing already journalled (each record is one write(2)); a power failure
// loses at most this much, and the disk is not asked to sync more than once a second.
constexpr std::chrono::milliseconds kJournalSyncInterval(1000);
// Tiles not yet rendered show in the preview as this grey.
constexpr float kPendingGrey = 0.5f;

TileBookRules RulesOf(const FarmOptions& options, const render::RenderSettings& settings) {
    TileBookRules rules;
    rules.maxTileAttempts = options.maxTileAttempts;
    rules.speculate = options.speculate;
    rules.speculateAfterSeconds = options.speculateAfterSeconds;
    rules.speculateMedianMultiple = options.speculateMedianMultiple;
    rules.tileTimeoutSeconds = options.tileTimeoutSeconds;
    rules.verifyFraction = options.verifyFraction;
    rules.verifySeed = settings.seed;
    return rules;
}

}  // namespace

Coordinator::Coordinator(const farm::SceneBundle& bundle, const render::RenderSettings& settings,
                         const FarmOptions& options)
    : options_(options),
      board_([] { return net::Clock::now(); }),
      router_(context_, zmq::socket_type::router),
      progress_(options.progressBar, stderr) {
    // Lent, not owned: the caller's bundle outlives the render.
    only_ = &AddJob(std::shared_ptr<const farm::SceneBundle>(&bundle, [](const auto*) {}), settings,
                    NewRenderId(), 0);
}

Coordinator::Coordinator(const FarmOptions& options, ServiceLink link)
    : options_(options),
      service_(link),
      board_([] { return net::Clock::now(); }),
      router_(context_, zmq::socket_type::router),
      progress_(false, stderr) {}

RenderJob& Coordinator::AddJob(std::shared_ptr<const farm::SceneBundle> bundle,
                               const render::RenderSettings& settings, uint64_t renderId,
                               int priority) {
    auto job = std::make_unique<RenderJob>(std::move(bundle), settings, renderId, board_,
                                           RulesOf(options_, settings), priority);
    RenderJob& added = *job;
    jobs_[renderId] = std::move(job);
    return added;
}

RenderJob* Coordinator::FindJob(uint64_t renderId) {
    auto it = jobs_.find(renderId);
    return it == jobs_.end() ? nullptr : it->second.get();
}

RenderJob* Coordinator::JobWithBundle(const std::string& hash) {
    for (auto& [id, job] : jobs_) {
        if (job->bundleHash == hash) return job.get();
    }
    return nullptr;
}

Status Coordinator::Start() {
    if (only_) {
        RAYFARM_RETURN_IF_ERROR(Prepare(*only_));
        // Nothing a worker sends is bigger than its largest tile's result: a frame that claims
        // more is dropped with its connection before libzmq allocates it.
        net::ConfigureSocket(router_, farm::LargestWorkerMessageBytes(only_->settings));
    } else {
        net::ConfigureSocket(router_, service_->rules.maxWorkerMessageBytes);
    }
    fileBudget_ = FileBudgetFor(RaiseOpenFileLimit(), kHardMaxConnectionsWithoutHello);
    spdlog::debug(
        "farm: {} file descriptors: {} for workers, {} for connections to say hello, {} "
        "for the coordinator's own files",
        fileBudget_.limit, fileBudget_.workers, fileBudget_.waiting, fileBudget_.own);
    gate_.emplace(context_, router_,
                  net::GateRules{kHelloWithinSeconds,
                                 std::min(kMaxConnectionsWithoutHello, fileBudget_.waiting),
                                 kHelloChanceSeconds, fileBudget_.waiting});
    RAYFARM_RETURN_IF_ERROR(StartCurve());
    if (only_) RAYFARM_RETURN_IF_ERROR(OpenJournal(*only_));
    RAYFARM_RETURN_IF_ERROR(BindAndStartLocalWorkers());
    lastUsable_ = net::Clock::now();
    if (only_) {
        spdlog::info("farm: render {}: {} tiles of {} px, scene bundle {} ({} files)", Short(),
                     only_->layout.tileCount(), only_->settings.tileSize, only_->bundleHash,
                     only_->bundle.files.size());
    }
    return Status::Ok();
}

Status Coordinator::OpenJournal(RenderJob& job) {
    const std::string& path = options_.journalPath;
    if (path.empty()) {
        if (options_.resume) return Status::Error("--resume needs a journal");
        return Status::Ok();
    }
    const JournalHeader header = JournalHeaderOf(job.bundleHash, job.settingsMessage);
    std::error_code ignored;
    if (!options_.resume) {
        if (std::filesystem::exists(path, ignored)) {
            spdlog::warn(
                "farm: render {}: replacing the journal {} of an earlier render (add "
                "--resume to continue it instead)",
                Short(), path);
        }
        Expected<JournalWriter> writer = JournalWriter::Create(path, header, kJournalSyncInterval);
        if (!writer.ok()) return writer.status();
        job.journal.emplace(std::move(*writer));
        return Status::Ok();
    }
    if (!std::filesystem::exists(path, ignored)) {
        return Status::Error(path + ": no journal to resume from; render without --resume");
    }
    Expected<JournalContents> contents = ReadJournal(path);
    if (!contents.ok()) {
        return Status::Error(contents.status().message() +
                             "; render without --resume to start over");
    }
    Expected<ReplayedTiles> replayed = ReplayJournal(path, *contents, header, job.assembler);
    if (!replayed.ok()) return replayed.status();
    for (int index : replayed->tileIndices) job.book.MarkDone(index);
    job.tilesReused = int(replayed->tileIndices.size());
    if (replayed->droppedBytes > 0) {
        spdlog::warn(
            "farm: render {}: {}: {} bytes after the last whole record dropped (a "
            "record torn by the crash); those tiles are rendered again",
            Short(), path, replayed->droppedBytes);
    }
    spdlog::info("farm: render {}: resuming from {}: {} of {} tiles reused", Short(), path,
                 job.tilesReused, job.layout.tileCount());
    Expected<JournalWriter> writer = JournalWriter::Continue(path, *contents, kJournalSyncInterval);
    if (!writer.ok()) return writer.status();
    job.journal.emplace(std::move(*writer));
    return Status::Ok();
}

void Coordinator::Journal(RenderJob& job, const std::string& record) {
    if (!job.journal) return;
    if (Status s = job.journal->Append(record); !s.ok()) {
        // The image does not need the journal; only a resume after a crash would.
        const std::string warning = s.message() + "; the render goes on without a journal";
        spdlog::warn("farm: render {}: {}", job.Short(), warning);
        warnings_.push_back(warning);
        job.journal.reset();
    }
}

Status Coordinator::Stopped(int signal) {
    const char* name = signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "a signal";
    std::string message = "stopped by " + std::string(name) + " with " +
                          std::to_string(only_->assembler.tilesDone()) + " of " +
                          std::to_string(only_->layout.tileCount()) +
                          " tiles done; workers released";
    if (only_->journal) {
        if (Status s = only_->journal->Sync(); !s.ok()) {
            spdlog::warn("farm: render {}: {}", Short(), s.message());
        }
        message += "; " + only_->journal->path() +
                   " keeps them: run the same command with --resume to continue";
    }
    return Status::Error(message);
}

Expected<FarmOutput> Coordinator::Run() {
    const StopSignals stopSignals;
    Status status = Start();
    // SIGHUP means "read the allow-list again" only where there is one; elsewhere it keeps
    // its default, ending the process.
    std::optional<ReloadSignal> reloadSignal;
    if (status.ok() && authenticator_) reloadSignal.emplace();
    if (status.ok()) status = Loop();
    ReportGate();
    ReleaseAll();
    local_.Stop(kLocalWorkerGraceSeconds, ReleasedLocalWorkers());
    if (!status.ok()) {
        progress_.Finish(Progress());
        return status;
    }
    Report(true);
    LogVerification(*only_);
    return Output();
}

namespace {

void SummariseCosts(FarmOutput& out) {
    std::vector<double> joins;
    double overhead = 0;
    int tiles = 0;
    for (const WorkerStats& s : out.workers) {
        if (s.joinSeconds >= 0) joins.push_back(s.joinSeconds);
        if (s.overheadSecondsPerTile >= 0) {
            overhead += s.overheadSecondsPerTile * s.tiles;
            tiles += s.tiles;
        }
    }
    if (!joins.empty()) {
        std::sort(joins.begin(), joins.end());
        out.joinSeconds = joins[joins.size() / 2];
    }
    if (tiles > 0) out.overheadSecondsPerTile = overhead / tiles;
}

}  // namespace

FarmOutput Coordinator::Output() {
    const TileBook& book = only_->book;
    FarmOutput out;
    out.image = only_->assembler.Finish();
    out.rays = only_->assembler.rays();
    out.seconds = clock_.Seconds();
    out.tiles = only_->layout.tileCount();
    std::map<std::string, WorkerStats> byId;
    for (const WorkerStats& s : retired_) byId[s.id] = s;
    for (auto& [peer, w] : workers_) {
        w.stats.state = book.Blocked(peer) ? "banned" : "finished";
        CloseStats(w);
        byId[w.stats.id] = w.stats;
    }
    for (const std::string& id : joinOrder_) {
        if (byId.count(id)) out.workers.push_back(byId[id]);
    }
    for (const WorkerStats& s : out.workers) out.busySeconds += s.busySeconds;
    SummariseCosts(out);
    out.bytesReceived = counters_.received;
    out.bytesSent = counters_.sent;
    out.bytesPerPixel = double(out.bytesReceived + out.bytesSent) /
                        (double(only_->settings.width) * only_->settings.height);
    out.bundlesSent = bundlesSent_;
    const TileBook::Counters& c = book.counters();
    out.tilesRequeued = c.tilesRequeued;
    out.tileFailures = c.tileFailures;
    out.backupCopies = c.backupCopies;
    out.backupWins = c.backupWins;
    out.tilesTimedOut = c.tilesTimedOut;
    out.resultsRejected = c.resultsRejected;
    out.tilesChecked = c.tilesChecked;
    out.verifyMismatches = c.mismatches;
    out.ownRenders = c.ownRenders;
    out.tilesDiscarded = c.tilesDiscarded;
    out.liars = c.liars;
    out.tilesReused = only_->tilesReused;
    out.warnings = warnings_;
    spdlog::info(
        "farm: render {}: {} tiles in {:.2f} s by {} workers; {:.1f} bytes/pixel on the wire",
        Short(), out.tiles, out.seconds, out.workers.size(), out.bytesPerPixel);
    return out;
}

Status Coordinator::Loop() {
    while (service_ || !only_->assembler.Complete()) {
        // The service also sleeps on its wake-up, so a job submitted over HTTP is read from
        // the store and dealt at once, not after the rest of the poll.
        const util::Wakeup* wakeup = service_ ? service_->jobsChanged : nullptr;
        zmq::pollitem_t items[2] = {{router_.handle(), 0, ZMQ_POLLIN, 0},
                                    {nullptr, wakeup ? wakeup->fd() : -1, ZMQ_POLLIN, 0}};
        try {
            zmq::poll(items, wakeup ? 2 : 1, service_ ? ServicePoll(kPollInterval) : kPollInterval);
        } catch (const zmq::error_t& e) {
            if (e.num() != EINTR) return Status::Error(std::string("farm: poll: ") + e.what());
        }
        if (const int signal = StopSignals::Received()) {
            return service_ ? Status::Ok() : Stopped(signal);
        }
        if (service_ && service_->stop && service_->stop->load()) return Status::Ok();
        // The service's pulse: GET /api/health says the farm is stuck when this stops.
        if (service_ && service_->status) service_->status->Tick(net::Clock::now());
        // Before reading: a revoked worker's last words are not heard.
        CheckRevocations(net::Clock::now());
        net::Incoming incoming;
        for (int i = 0; i < kMaxMessagesPerPoll && net::ReceiveFrom(router_, &incoming, &counters_);
             ++i) {
            HandleMessage(incoming);
            if (fatal_) return *fatal_;
        }
        // After the messages: a hello that waited in the queue through a slow turn still counts.
        gate_->Update(net::Clock::now());
        RAYFARM_RETURN_IF_ERROR(CollectOwnResults());
        const auto now = net::Clock::now();
        CheckLocalProcesses();
        CheckLiveness(now);
        if (Status expired = board_.ExpireDeadlines(); !expired.ok()) {
            // A tile that failed too often fails its job; a service goes on with the others.
            if (!service_) return expired;
            spdlog::warn("farm: render {}: {}", Short(), expired.message());
        }
        if (service_) {
            // The store's changes before dealing: a job that came in this turn (the wake-up
            // above) is dealt in this turn too, not after the next poll.
            RAYFARM_RETURN_IF_ERROR(FinishJobs());
            RAYFARM_RETURN_IF_ERROR(Reconcile());
        }
        Dispatch();
        for (auto& [peer, w] : workers_) {
            if (!w.heartbeat.Due(now)) continue;
            proto::Envelope beat;
            beat.mutable_heartbeat();
            SendTo(peer, beat);
        }
        if (service_) {
            RestartLocalWorkers(now);
            PublishStatus();
            continue;
        }
        RAYFARM_RETURN_IF_ERROR(CheckTimeout(now));
        Report(false);
    }
    return Status::Ok();
}

void Coordinator::ReportGate() const {
    if (!gate_) return;
    const net::ConnectionGate::Counters& c = gate_->counters();
    if (c.closedSilent + c.closedExcess + c.hungUp + refusedFull_ + closedConnectionMessages_ +
            peerTroubleLines_.totalHeldBack() ==
        0) {
        return;
    }
    spdlog::warn(
        "farm: render {}: {} connections, {} said hello; closed {} that said nothing "
        "for {:.0f} s and {} beyond the {} that may wait at once (or {} for under "
        "{:.0f} s), and {} of workers that went; refused {} hellos beyond the {} workers "
        "that {} open files allow; ignored {} messages of closed connections; held back {} "
        "log lines about bad messages",
        Short(), c.accepted, c.introduced, c.closedSilent, kHelloWithinSeconds, c.closedExcess,
        std::min(kMaxConnectionsWithoutHello, fileBudget_.waiting), fileBudget_.waiting,
        kHelloChanceSeconds, c.hungUp, refusedFull_, fileBudget_.workers, fileBudget_.limit,
        closedConnectionMessages_, peerTroubleLines_.totalHeldBack());
}

WorkerConnection* Coordinator::Find(const std::string& peer) {
    auto it = workers_.find(peer);
    return it == workers_.end() ? nullptr : &it->second;
}

bool Coordinator::SendTo(const std::string& peer, const proto::Envelope& envelope) {
    bool sent = net::SendTo(router_, peer, envelope, &counters_);
    if (WorkerConnection* w = Find(peer); w && sent) w->heartbeat.Sent(net::Clock::now());
    return sent;
}

void Coordinator::Dispatch() {
    // Hold the tiles until enough workers are ready (or waiting is over), so a short render
    // is really shared.
    const bool waiting = options_.waitForWorkers > 0 &&
                         clock_.Seconds() < options_.workerTimeoutSeconds &&
                         board_.ReadyWorkers() < options_.waitForWorkers;
    if (!waiting) board_.Deal();
    SendOrders();
}

void Coordinator::SendOrders() {
    for (const Order& order : board_.TakeOrders()) {
        RenderJob* job = FindJob(order.key.renderId);
        // A job dropped meanwhile still has its cancels to send; nothing else of it.
        if (!job && order.kind != Order::Kind::kCancel) continue;
        if (order.kind == Order::Kind::kRenderHere) {
            job->ownRenderer.Request(order.key.tileIndex);
            continue;
        }
        if (order.kind == Order::Kind::kDiscard) {
            Discard(order);
            continue;
        }
        proto::Envelope envelope;
        if (order.kind == Order::Kind::kDeal) {
            proto::TileJob* tileJob = envelope.mutable_tile_job();
            farm::ToProto(order.key, tileJob->mutable_key());
            tileJob->set_bundle_hash(job->bundleHash);
            *tileJob->mutable_settings() = job->settingsMessage;
        } else {
            // Its credit comes back with the worker's answer (a TileFailed{cancelled}, or the
            // result from a worker that finished first or does not know CancelTile).
            farm::ToProto(order.key, envelope.mutable_cancel_tile()->mutable_key());
        }
        SendTo(order.peer, envelope);
    }
}

FarmProgress Coordinator::Progress() const {
    FarmProgress p;
    p.tilesDone = only_->assembler.tilesDone();
    p.tileCount = only_->layout.tileCount();
    p.elapsedSeconds = clock_.Seconds();
    for (const auto& [peer, w] : workers_) {
        if (only_->book.Blocked(peer)) continue;
        ++p.workersAlive;
        WorkerStats s = w.stats;
        s.tilesPerSecond = s.tiles / std::max(1e-9, w.joined.Seconds());
        p.workers.push_back(s);
    }
    return p;
}

void Coordinator::Report(bool final) {
    if (!final && sinceProgress_.Seconds() < kProgressIntervalSeconds) return;
    sinceProgress_.Restart();
    const FarmProgress p = Progress();
    if (options_.onProgress) options_.onProgress(p);
    if (final) {
        progress_.Finish(p);
    } else {
        progress_.Update(p);
    }
    if (!options_.previewPath.empty() &&
        (final || sincePreview_.Seconds() >= options_.previewSeconds)) {
        sincePreview_.Restart();
        WritePreview(options_.previewPath, only_->assembler.Preview(Color(kPendingGrey)),
                     std::to_string(only_->assembler.tilesDone()) + "/" +
                         std::to_string(only_->layout.tileCount()) + " tiles");
    }
}

Expected<FarmOutput> RenderOnFarm(const farm::SceneBundle& bundle,
                                  const render::RenderSettings& settings,
                                  const FarmOptions& options) {
    if (settings.width < 1 || settings.height < 1 || settings.tileSize < 1 ||
        settings.samplesPerAxis < 1) {
        return Status::Error("farm: render settings " + settings.Describe() + " are invalid");
    }
    if (!(options.verifyFraction >= 0 && options.verifyFraction <= 1)) {
        return Status::Error("farm: the fraction of tiles to verify must be in [0, 1], not " +
                             std::to_string(options.verifyFraction));
    }
    Coordinator coordinator(bundle, settings, options);
    return coordinator.Run();
}

}  // namespace rayfarm::coordinator
