#include "coordinator/farm.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <zmq.hpp>

#include "common/farm/convert.h"
#include "common/farm/protocol.h"
#include "common/farm/tile_key.h"
#include "common/image/image.h"
#include "common/net/framing.h"
#include "common/net/heartbeat.h"
#include "common/render/assembler.h"
#include "common/render/filter.h"
#include "common/util/log.h"
#include "common/util/stopwatch.h"
#include "coordinator/farm_processes.h"
#include "coordinator/farm_progress.h"

namespace rayfarm::coordinator {
namespace {

// A private folder for the local workers' ipc:// endpoint, removed on every way out.
class TempDir {
public:
    TempDir() {
        std::string pattern = (std::filesystem::temp_directory_path() / "rayfarm-XXXXXX").string();
        if (mkdtemp(pattern.data()) != nullptr) path_ = pattern;
    }
    ~TempDir() {
        if (path_.empty()) return;
        std::error_code ignored;
        std::filesystem::remove_all(path_, ignored);
    }
    const std::string& path() const { return path_; }

private:
    std::string path_;
};

std::string Short(uint64_t renderId) {
    char text[16];
    std::snprintf(text, sizeof text, "%08llx",
                  static_cast<unsigned long long>(renderId & 0xffffffffull));
    return text;
}

enum class TileStage { kPending, kAssigned, kDone };

// One copy of a tile dealt to a worker. Its attempt number, unique within the tile, fences
// the result: only a copy still listed here can be accepted.
struct TileCopy {
    std::string peer;
    int attempt = 0;
    net::Clock::time_point dealt;
    bool backup = false;  // the speculative second copy
};

struct TileState {
    TileStage stage = TileStage::kPending;
    int attempt = 0;  // copies dealt so far
    int failures = 0;
    std::vector<TileCopy> copies;  // in flight: one, or two while a backup runs
    std::string lastFailedPeer;
    std::string lastError;
};

struct Worker {
    std::string peer;  // ROUTER routing id
    WorkerStats stats;
    int credits = 0;
    int maxCredits = 0;
    int failures = 0;
    bool banned = false;
    std::vector<int> inFlight;  // tile indices
    net::Liveness liveness;
    net::HeartbeatTimer heartbeat;
    util::Stopwatch joined;
};

class Coordinator {
public:
    Coordinator(const farm::SceneBundle& bundle, const render::RenderSettings& settings,
                const FarmOptions& options)
        : bundle_(bundle),
          settings_(settings),
          options_(options),
          filter_(settings.filter, settings.samplesPerAxis, settings.filterSigma),
          layout_(settings.width, settings.height, settings.tileSize, filter_),
          assembler_(layout_, filter_),
          tiles_(size_t(layout_.tileCount())),
          router_(context_, zmq::socket_type::router),
          progress_(options.progressBar, stderr) {
        std::random_device random;
        renderId_ = (uint64_t(random()) << 32) ^ uint64_t(random()) ^
                    uint64_t(net::Clock::now().time_since_epoch().count());
        for (int i = 0; i < layout_.tileCount(); ++i) pending_.push_back(i);
    }

    Expected<FarmOutput> Run();

private:
    Status Start();
    Status Loop();
    void HandleMessage(const net::Incoming& incoming);
    void HandleHello(const std::string& peer, const proto::Hello& hello);
    Status HandleResult(Worker& worker, const proto::TileResult& result);
    Status HandleFailure(Worker& worker, const proto::TileFailed& failed);
    void Dispatch();
    void DispatchBackups(std::vector<const Worker*>& skipped);
    void Deal(int index, Worker& worker, bool backup);
    void CancelCopy(int index, const TileCopy& copy, const std::string& why);
    Status RecordFailure(int index, Worker* worker, const std::string& message);
    void Retire(Worker& worker, const std::string& state, bool requeue);
    void Requeue(int tile);
    Status CheckTileDeadlines(net::Clock::time_point now);
    double BackupThresholdSeconds();
    void CheckLiveness(net::Clock::time_point now);
    void CheckLocalProcesses();
    Status CheckTimeout(net::Clock::time_point now);
    void ReleaseAll();
    void Report(bool final);
    void WritePreview();
    FarmProgress Progress() const;
    bool SendTo(const std::string& peer, const proto::Envelope& envelope);
    Worker* Find(const std::string& peer);
    bool Fenced(const Worker& worker, uint64_t renderId, int tileIndex, int attempt) const;

    const farm::SceneBundle& bundle_;
    const render::RenderSettings settings_;
    const FarmOptions& options_;
    util::Stopwatch clock_;
    render::Filter filter_;
    render::FrameLayout layout_;
    render::Assembler assembler_;
    std::vector<TileState> tiles_;
    std::deque<int> pending_;
    uint64_t renderId_ = 0;
    std::string bundleHash_;
    proto::Envelope bundleMessage_;
    proto::RenderSettings settingsMessage_;

    zmq::context_t context_;
    zmq::socket_t router_;
    net::WireCounters counters_;
    TempDir tempDir_;
    LocalWorkers local_;
    std::vector<std::string> localExits_;

    std::map<std::string, Worker> workers_;  // by routing id
    std::vector<WorkerStats> retired_;
    std::vector<std::string> joinOrder_;  // worker ids, for the output
    int nextWorkerNumber_ = 1;
    std::vector<std::string> refusals_;
    std::vector<std::string> warnings_;
    net::Clock::time_point lastUsable_;
    int bundlesSent_ = 0;
    int tilesRequeued_ = 0;
    int tileFailures_ = 0;
    int backupCopies_ = 0;
    int backupWins_ = 0;
    int tilesTimedOut_ = 0;
    std::vector<double> latencies_;  // deal-to-result seconds of accepted tiles
    double medianLatency_ = 0;
    size_t medianOf_ = 0;  // latencies_.size() when medianLatency_ was computed
    std::optional<Status> fatal_;

    ProgressPrinter progress_;
    util::Stopwatch sinceProgress_;
    util::Stopwatch sincePreview_;
};

Status Coordinator::Start() {
    bundleHash_ = farm::BundleHash(bundle_);
    farm::ToProto(bundle_, bundleHash_, bundleMessage_.mutable_bundle());
    farm::ToProto(settings_, &settingsMessage_);

    net::ConfigureSocket(router_);
    if (!options_.listen.empty()) {
        try {
            router_.bind(options_.listen);
        } catch (const zmq::error_t& e) {
            return Status::Error("cannot listen on " + options_.listen + ": " + e.what());
        }
        const std::string endpoint = router_.get(zmq::sockopt::last_endpoint);
        spdlog::info("farm: render {}: listening for workers on {}", Short(renderId_), endpoint);
        if (options_.onListening) options_.onListening(endpoint);
    }
    if (options_.localWorkers > 0) {
        if (tempDir_.path().empty()) {
            return Status::Error(
                "cannot create a private folder for the local workers' "
                "endpoint in " +
                std::filesystem::temp_directory_path().string());
        }
        const std::string endpoint = "ipc://" + tempDir_.path() + "/farm.ipc";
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
        args.insert(args.end(), options_.localWorkerArgs.begin(), options_.localWorkerArgs.end());
        const std::string binary =
            options_.workerBinary.empty() ? DefaultWorkerBinary() : options_.workerBinary;
        RAYFARM_RETURN_IF_ERROR(local_.Start(options_.localWorkers, binary, args));
    }
    if (options_.listen.empty() && options_.localWorkers <= 0) {
        return Status::Error("a farm render needs local workers or a --listen endpoint");
    }
    lastUsable_ = net::Clock::now();
    spdlog::info("farm: render {}: {} tiles of {} px, scene bundle {} ({} files)", Short(renderId_),
                 layout_.tileCount(), settings_.tileSize, bundleHash_, bundle_.files.size());
    return Status::Ok();
}

Expected<FarmOutput> Coordinator::Run() {
    Status status = Start();
    if (status.ok()) status = Loop();
    ReleaseAll();
    // Released local workers exit on their own (--once); stragglers get SIGTERM, then -9.
    local_.Stop(2.0);
    if (!status.ok()) {
        progress_.Finish(Progress());
        return status;
    }
    Report(true);

    FarmOutput out;
    out.image = assembler_.Finish();
    out.rays = assembler_.rays();
    out.seconds = clock_.Seconds();
    out.tiles = layout_.tileCount();
    std::map<std::string, WorkerStats> byId;
    for (const WorkerStats& s : retired_) byId[s.id] = s;
    for (auto& [peer, w] : workers_) {
        w.stats.state = w.banned ? "banned" : "finished";
        byId[w.stats.id] = w.stats;
    }
    for (const std::string& id : joinOrder_) {
        if (byId.count(id)) out.workers.push_back(byId[id]);
    }
    for (const WorkerStats& s : out.workers) out.busySeconds += s.busySeconds;
    out.bytesReceived = counters_.received;
    out.bytesSent = counters_.sent;
    out.bytesPerPixel =
        double(out.bytesReceived + out.bytesSent) / (double(settings_.width) * settings_.height);
    out.bundlesSent = bundlesSent_;
    out.tilesRequeued = tilesRequeued_;
    out.tileFailures = tileFailures_;
    out.backupCopies = backupCopies_;
    out.backupWins = backupWins_;
    out.tilesTimedOut = tilesTimedOut_;
    out.warnings = warnings_;
    spdlog::info(
        "farm: render {}: {} tiles in {:.2f} s by {} workers; {:.1f} bytes/pixel on "
        "the wire",
        Short(renderId_), out.tiles, out.seconds, out.workers.size(), out.bytesPerPixel);
    return out;
}

Status Coordinator::Loop() {
    while (!assembler_.Complete()) {
        zmq::pollitem_t item{router_.handle(), 0, ZMQ_POLLIN, 0};
        try {
            zmq::poll(&item, 1, std::chrono::milliseconds(50));
        } catch (const zmq::error_t& e) {
            if (e.num() != EINTR) return Status::Error(std::string("farm: poll: ") + e.what());
        }
        net::Incoming incoming;
        // Bounded batch so heartbeats and liveness keep up under a flood of results.
        for (int i = 0; i < 256 && net::ReceiveFrom(router_, &incoming, &counters_); ++i) {
            HandleMessage(incoming);
            if (fatal_) return *fatal_;
        }
        const auto now = net::Clock::now();
        CheckLocalProcesses();
        CheckLiveness(now);
        RAYFARM_RETURN_IF_ERROR(CheckTileDeadlines(now));
        Dispatch();
        for (auto& [peer, w] : workers_) {
            if (w.heartbeat.Due(now)) {
                proto::Envelope beat;
                beat.mutable_heartbeat();
                SendTo(peer, beat);
            }
        }
        RAYFARM_RETURN_IF_ERROR(CheckTimeout(now));
        Report(false);
    }
    return Status::Ok();
}

Worker* Coordinator::Find(const std::string& peer) {
    auto it = workers_.find(peer);
    return it == workers_.end() ? nullptr : &it->second;
}

bool Coordinator::SendTo(const std::string& peer, const proto::Envelope& envelope) {
    bool sent = net::SendTo(router_, peer, envelope, &counters_);
    if (Worker* w = Find(peer); w && sent) w->heartbeat.Sent(net::Clock::now());
    return sent;
}

void Coordinator::HandleMessage(const net::Incoming& incoming) {
    Worker* worker = Find(incoming.peer);
    const std::string who = worker ? worker->stats.id : "unknown peer";
    if (!incoming.status.ok()) {
        spdlog::warn("farm: render {}: worker {}: {}", Short(renderId_), who,
                     incoming.status.message());
        proto::Envelope error;
        error.mutable_protocol_error()->set_message(incoming.status.message());
        SendTo(incoming.peer, error);
        if (worker) worker->liveness.Heard(net::Clock::now());
        return;
    }
    const proto::Envelope& e = incoming.envelope;
    if (e.has_hello()) {
        HandleHello(incoming.peer, e.hello());
        return;
    }
    if (!worker) {
        // A worker we declared dead, or one from before a coordinator restart: it must say
        // hello again (on a fresh connection) before it gets work.
        if (e.has_goodbye() || e.has_protocol_error()) return;
        spdlog::debug("farm: render {}: {} from an unknown peer; asking it to reconnect",
                      Short(renderId_), net::BodyName(e));
        proto::Envelope error;
        error.mutable_protocol_error()->set_message("unknown worker: say hello again");
        error.mutable_protocol_error()->set_reconnect(true);
        SendTo(incoming.peer, error);
        return;
    }
    worker->liveness.Heard(net::Clock::now());
    Status status = Status::Ok();
    switch (e.body_case()) {
        case proto::Envelope::kHeartbeat:
            break;
        case proto::Envelope::kCredit: {
            const int count = e.credit().count();
            if (count < 0 || count > 4096) {
                spdlog::warn("farm: render {}: worker {}: credit of {} ignored", Short(renderId_),
                             who, count);
                break;
            }
            worker->maxCredits = std::max(worker->maxCredits, worker->credits + count);
            worker->credits += count;
            break;
        }
        case proto::Envelope::kBundleRequest:
            if (e.bundle_request().hash() == bundleHash_) {
                spdlog::info("farm: render {}: sending scene bundle {} to worker {}",
                             Short(renderId_), bundleHash_, who);
                SendTo(incoming.peer, bundleMessage_);
                ++bundlesSent_;
            } else {
                proto::Envelope error;
                error.mutable_protocol_error()->set_message("no scene bundle " +
                                                            e.bundle_request().hash());
                SendTo(incoming.peer, error);
            }
            break;
        case proto::Envelope::kTileResult:
            status = HandleResult(*worker, e.tile_result());
            break;
        case proto::Envelope::kTileFailed:
            status = HandleFailure(*worker, e.tile_failed());
            break;
        case proto::Envelope::kGoodbye:
            spdlog::info("farm: render {}: worker {} leaves ({}); {} tiles go back to the queue",
                         Short(renderId_), who, e.goodbye().reason(), worker->inFlight.size());
            Retire(*worker, "left", true);
            break;
        case proto::Envelope::kProtocolError:
            spdlog::warn("farm: render {}: worker {} reports: {}", Short(renderId_), who,
                         e.protocol_error().message());
            break;
        default: {
            spdlog::warn("farm: render {}: worker {}: unexpected {}; ignored", Short(renderId_),
                         who, net::BodyName(e));
            proto::Envelope error;
            error.mutable_protocol_error()->set_message(std::string("unexpected ") +
                                                        net::BodyName(e));
            SendTo(incoming.peer, error);
            break;
        }
    }
    if (!status.ok()) fatal_ = status;
}

void Coordinator::HandleHello(const std::string& peer, const proto::Hello& hello) {
    const std::string where = hello.host() + " pid " + std::to_string(hello.pid());
    if (hello.protocol_version() != farm::kProtocolVersion) {
        const std::string reason = "worker on " + where + " speaks farm protocol version " +
                                   std::to_string(hello.protocol_version()) +
                                   ", this coordinator speaks version " +
                                   std::to_string(farm::kProtocolVersion);
        spdlog::error("farm: render {}: refused: {}", Short(renderId_), reason);
        refusals_.push_back(reason);
        proto::Envelope refused;
        refused.mutable_refused()->set_reason(reason);
        SendTo(peer, refused);
        return;
    }
    if (Worker* existing = Find(peer)) {
        // The same connection saying hello twice: start it over.
        Retire(*existing, "left", true);
    }
    const auto now = net::Clock::now();
    Worker w{peer,
             {},
             0,
             0,
             0,
             false,
             {},
             net::Liveness(options_.deadAfterSeconds, now),
             net::HeartbeatTimer(options_.heartbeatSeconds, now),
             {}};
    w.stats.id = "w" + std::to_string(nextWorkerNumber_++);
    w.stats.host = hello.host();
    w.stats.pid = hello.pid();
    w.stats.threads = hello.threads();
    w.stats.local = hello.host() == farm::HostName() && local_.Owns(pid_t(hello.pid()));
    w.stats.state = "working";
    // What may make this worker's samples differ from the coordinator's own in the last bits:
    // logged, and listed in the render's warnings.
    const auto warnDiffers = [&](const std::string& what) {
        const std::string warning = "worker " + w.stats.id + " on " + where + " " + what +
                                    ": images may differ in the last bits";
        spdlog::warn("farm: render {}: {}", Short(renderId_), warning);
        warnings_.push_back(warning);
    };
    if (hello.build_id() != farm::BuildId()) {
        warnDiffers("runs build " + hello.build_id() + ", this coordinator build " +
                    farm::BuildId());
    }
    // An older worker does not say; nothing to compare then.
    if (!hello.math_variant().empty() && hello.math_variant() != farm::MathVariant()) {
        warnDiffers("runs the C library's " + hello.math_variant() +
                    " math code, this coordinator its " + farm::MathVariant() +
                    " code, and powf rounds differently in rare cases (deploy/README.md, "
                    "\"Same build everywhere\")");
    }
    spdlog::info("farm: render {}: worker {} joined from {} ({} threads{})", Short(renderId_),
                 w.stats.id, where, hello.threads(), w.stats.local ? ", local" : "");
    joinOrder_.push_back(w.stats.id);
    auto [it, inserted] = workers_.insert_or_assign(peer, std::move(w));
    (void)inserted;

    proto::Envelope welcome;
    proto::Welcome* m = welcome.mutable_welcome();
    m->set_worker_id(it->second.stats.id);
    m->set_protocol_version(farm::kProtocolVersion);
    m->set_build_id(farm::BuildId());
    m->set_heartbeat_seconds(options_.heartbeatSeconds);
    m->set_dead_after_seconds(options_.deadAfterSeconds);
    m->set_credits_per_thread(std::max(1, options_.creditsPerWorker));
    SendTo(peer, welcome);
}

bool Coordinator::Fenced(const Worker& worker, uint64_t renderId, int tileIndex,
                         int attempt) const {
    if (renderId != renderId_ || tileIndex < 0 || tileIndex >= layout_.tileCount()) return true;
    const TileState& tile = tiles_[size_t(tileIndex)];
    if (tile.stage != TileStage::kAssigned) return true;
    return std::none_of(tile.copies.begin(), tile.copies.end(), [&](const TileCopy& c) {
        return c.peer == worker.peer && c.attempt == attempt;
    });
}

Status Coordinator::HandleResult(Worker& worker, const proto::TileResult& message) {
    // Every result returns the credit its job took, accepted or not.
    worker.credits = std::min(worker.credits + 1, std::max(1, worker.maxCredits));
    const int index = message.key().tile_index();
    auto& inFlight = worker.inFlight;
    if (Fenced(worker, message.key().render_id(), index, message.key().attempt())) {
        spdlog::debug("farm: render {}: worker {}: late result for tile {} attempt {} dropped",
                      Short(renderId_), worker.stats.id, index, message.key().attempt());
        return Status::Ok();
    }
    inFlight.erase(std::remove(inFlight.begin(), inFlight.end(), index), inFlight.end());
    Expected<render::TileResult> result = farm::FromProto(message);
    Status status = result.ok() ? Status::Ok() : result.status();
    bool accepted = false;
    if (status.ok()) status = assembler_.Add(*result, &accepted);
    TileState& tile = tiles_[size_t(index)];
    if (!status.ok()) {
        // A malformed result is this attempt failing: log it, retry elsewhere.
        spdlog::warn("farm: render {}: worker {}: tile {} attempt {}: malformed result: {}",
                     Short(renderId_), worker.stats.id, index, message.key().attempt(),
                     status.message());
        const proto::Envelope failed = farm::TileFailedMessage(
            farm::FromProto(message.key()), "malformed result: " + status.message(),
            farm::TileFailure::kTile);
        inFlight.push_back(index);  // HandleFailure takes it out again
        worker.credits -= 1;        // ...and returns the credit once
        return HandleFailure(worker, failed.tile_failed());
    }
    const auto now = net::Clock::now();
    for (const TileCopy& copy : tile.copies) {
        if (copy.peer == worker.peer && copy.attempt == message.key().attempt()) {
            latencies_.push_back(net::SecondsBetween(copy.dealt, now));
            if (copy.backup) {
                ++backupWins_;
                spdlog::info("farm: render {}: worker {}: backup copy of tile {} won",
                             Short(renderId_), worker.stats.id, index);
            }
        }
    }
    const std::vector<TileCopy> losers = std::move(tile.copies);
    tile.copies.clear();
    tile.stage = TileStage::kDone;
    for (const TileCopy& copy : losers) {
        if (copy.peer != worker.peer || copy.attempt != message.key().attempt()) {
            CancelCopy(index, copy, "the other copy finished first");
        }
    }
    worker.stats.tiles += 1;
    worker.stats.rays += result->rays;
    worker.stats.busySeconds += result->seconds;
    spdlog::trace("farm: render {}: worker {}: tile {} attempt {} done", Short(renderId_),
                  worker.stats.id, index, message.key().attempt());
    return Status::Ok();
}

Status Coordinator::HandleFailure(Worker& worker, const proto::TileFailed& failed) {
    worker.credits = std::min(worker.credits + 1, std::max(1, worker.maxCredits));
    const int index = failed.key().tile_index();
    if (failed.bundle_error() && failed.key().render_id() == renderId_) {
        // The bundle is the same bytes everywhere: no other worker can do better.
        return Status::Error("worker " + worker.stats.id + " on " + worker.stats.host +
                             " cannot load the scene: " + failed.message());
    }
    if (Fenced(worker, failed.key().render_id(), index, failed.key().attempt())) {
        spdlog::debug("farm: render {}: worker {}: stale failure of tile {} attempt {} ignored",
                      Short(renderId_), worker.stats.id, index, failed.key().attempt());
        return Status::Ok();
    }
    auto& inFlight = worker.inFlight;
    inFlight.erase(std::remove(inFlight.begin(), inFlight.end(), index), inFlight.end());
    TileState& tile = tiles_[size_t(index)];
    std::erase_if(tile.copies, [&](const TileCopy& c) {
        return c.peer == worker.peer && c.attempt == failed.key().attempt();
    });
    spdlog::warn("farm: render {}: worker {}: tile {} attempt {} failed: {}", Short(renderId_),
                 worker.stats.id, index, failed.key().attempt(), failed.message());
    return RecordFailure(index, &worker, failed.message());
}

// The copy has been taken off the tile (and its worker's in-flight list) by the caller.
Status Coordinator::RecordFailure(int index, Worker* worker, const std::string& message) {
    TileState& tile = tiles_[size_t(index)];
    ++tileFailures_;
    ++tile.failures;
    tile.lastError = message;
    const std::string who = worker ? worker->stats.id : "(gone)";
    if (worker) {
        ++worker->failures;
        tile.lastFailedPeer = worker->peer;
    }
    if (tile.failures >= options_.maxTileAttempts) {
        return Status::Error("tile " + std::to_string(index) + " failed " +
                             std::to_string(tile.failures) + " times; last on worker " + who +
                             ": " + message);
    }
    // While the other copy still runs, it is the retry.
    if (tile.copies.empty() && tile.stage == TileStage::kAssigned) Requeue(index);
    if (worker && worker->failures >= options_.maxTileAttempts && !worker->banned) {
        worker->banned = true;
        worker->stats.state = "banned";
        spdlog::warn("farm: render {}: worker {} failed {} tiles; it gets no more",
                     Short(renderId_), worker->stats.id, worker->failures);
    }
    return Status::Ok();
}

void Coordinator::CancelCopy(int index, const TileCopy& copy, const std::string& why) {
    Worker* holder = Find(copy.peer);
    if (!holder) return;
    auto& inFlight = holder->inFlight;
    inFlight.erase(std::remove(inFlight.begin(), inFlight.end(), index), inFlight.end());
    spdlog::info("farm: render {}: worker {}: tile {} attempt {} cancelled: {}", Short(renderId_),
                 holder->stats.id, index, copy.attempt, why);
    // Its credit comes back with the worker's answer (a TileFailed{cancelled}, or the result
    // from a worker that finished first or does not know CancelTile), which fencing drops.
    proto::Envelope envelope;
    proto::CancelTile* cancel = envelope.mutable_cancel_tile();
    farm::ToProto(farm::TileKey{renderId_, index, copy.attempt}, cancel->mutable_key());
    SendTo(copy.peer, envelope);
}

Status Coordinator::CheckTileDeadlines(net::Clock::time_point now) {
    if (options_.tileTimeoutSeconds <= 0) return Status::Ok();
    for (int index = 0; index < layout_.tileCount(); ++index) {
        TileState& tile = tiles_[size_t(index)];
        if (tile.stage != TileStage::kAssigned) continue;
        std::vector<TileCopy> expired;
        std::erase_if(tile.copies, [&](const TileCopy& c) {
            const bool late = net::SecondsBetween(c.dealt, now) > options_.tileTimeoutSeconds;
            if (late) expired.push_back(c);
            return late;
        });
        for (const TileCopy& copy : expired) {
            char message[96];
            std::snprintf(message, sizeof message, "no result within the %g s tile deadline",
                          options_.tileTimeoutSeconds);
            ++tilesTimedOut_;
            Worker* holder = Find(copy.peer);
            spdlog::warn("farm: render {}: worker {}: tile {} attempt {}: {}", Short(renderId_),
                         holder ? holder->stats.id : "(gone)", index, copy.attempt, message);
            CancelCopy(index, copy, "past its deadline");
            RAYFARM_RETURN_IF_ERROR(RecordFailure(index, holder, message));
        }
    }
    return Status::Ok();
}

void Coordinator::Requeue(int index) {
    TileState& tile = tiles_[size_t(index)];
    tile.stage = TileStage::kPending;
    tile.copies.clear();
    pending_.push_front(index);  // requeued tiles first: they hold up the end of the render
    ++tilesRequeued_;
}

void Coordinator::Dispatch() {
    if (options_.waitForWorkers > 0 && clock_.Seconds() < options_.workerTimeoutSeconds) {
        int ready = 0;  // joined and granted credit
        for (const auto& [peer, w] : workers_) ready += w.maxCredits > 0 ? 1 : 0;
        if (ready < options_.waitForWorkers) return;
    }
    int usable = 0;
    for (const auto& [peer, w] : workers_) usable += w.banned ? 0 : 1;
    std::vector<const Worker*> skipped;  // nothing in the queue suits them this round
    while (!pending_.empty()) {
        // The usable worker with the most credit: it has the most room, and a fast worker,
        // returning credits sooner, comes up more often.
        Worker* best = nullptr;
        for (auto& [peer, w] : workers_) {
            if (w.banned || w.credits <= 0) continue;
            if (std::find(skipped.begin(), skipped.end(), &w) != skipped.end()) continue;
            if (!best || w.credits > best->credits) best = &w;
        }
        if (!best) return;
        // The first pending tile that did not just fail on this worker: a failed tile is
        // retried elsewhere whenever there is an elsewhere.
        auto it = pending_.begin();
        if (usable > 1) {
            while (it != pending_.end() && tiles_[size_t(*it)].lastFailedPeer == best->peer) ++it;
        }
        if (it == pending_.end()) {
            skipped.push_back(best);
            continue;
        }
        const int index = *it;
        pending_.erase(it);
        Deal(index, *best, false);
    }
    // Only an empty queue gets here (a worker with credit and nothing to take returned
    // above), so a backup never delays a tile that has not been dealt yet.
    if (options_.speculate && pending_.empty()) DispatchBackups(skipped);
}

double Coordinator::BackupThresholdSeconds() {
    if (latencies_.size() != medianOf_) {
        std::vector<double> sorted = latencies_;
        auto middle = sorted.begin() + std::ptrdiff_t(sorted.size() / 2);
        std::nth_element(sorted.begin(), middle, sorted.end());
        medianLatency_ = *middle;
        medianOf_ = latencies_.size();
    }
    return std::max(options_.speculateAfterSeconds,
                    options_.speculateMedianMultiple * medianLatency_);
}

// Runs when the queue is empty, so a backup only ever takes credit no pending tile wants.
void Coordinator::DispatchBackups(std::vector<const Worker*>& skipped) {
    const auto now = net::Clock::now();
    double threshold = -1;  // computed on first need: most calls find no free credit
    for (;;) {
        Worker* best = nullptr;
        for (auto& [peer, w] : workers_) {
            if (w.banned || w.credits <= 0) continue;
            if (std::find(skipped.begin(), skipped.end(), &w) != skipped.end()) continue;
            if (!best || w.credits > best->credits) best = &w;
        }
        if (!best) return;
        if (threshold < 0) threshold = BackupThresholdSeconds();
        // The oldest lone copy held by another worker and out longer than the threshold:
        // the oldest is the likeliest to be stuck, and holds up the end the longest.
        int oldest = -1;
        double oldestAge = threshold;
        for (int index = 0; index < layout_.tileCount(); ++index) {
            const TileState& t = tiles_[size_t(index)];
            if (t.stage != TileStage::kAssigned || t.copies.size() != 1) continue;
            if (t.copies[0].peer == best->peer) continue;
            const double age = net::SecondsBetween(t.copies[0].dealt, now);
            if (age >= oldestAge) {
                oldest = index;
                oldestAge = age;
            }
        }
        if (oldest < 0) {
            skipped.push_back(best);
            continue;
        }
        const TileCopy& original = tiles_[size_t(oldest)].copies[0];
        const Worker* holder = Find(original.peer);
        spdlog::info(
            "farm: render {}: tile {} attempt {} out on worker {} for {:.1f} s (backup after "
            "{:.1f} s): backup copy to worker {}",
            Short(renderId_), oldest, original.attempt, holder ? holder->stats.id : "(gone)",
            oldestAge, threshold, best->stats.id);
        ++backupCopies_;
        Deal(oldest, *best, true);
    }
}

void Coordinator::Deal(int index, Worker& worker, bool backup) {
    TileState& t = tiles_[size_t(index)];
    t.stage = TileStage::kAssigned;
    t.attempt += 1;
    t.copies.push_back({worker.peer, t.attempt, net::Clock::now(), backup});
    worker.credits -= 1;
    worker.inFlight.push_back(index);

    proto::Envelope envelope;
    proto::TileJob* job = envelope.mutable_tile_job();
    farm::ToProto(farm::TileKey{renderId_, index, t.attempt}, job->mutable_key());
    job->set_bundle_hash(bundleHash_);
    *job->mutable_settings() = settingsMessage_;
    SendTo(worker.peer, envelope);
}

void Coordinator::Retire(Worker& worker, const std::string& state, bool requeue) {
    // Its copies are void whatever happens next; a tile whose other copy still runs on
    // another worker waits for that one instead of going back to the queue.
    for (int index : worker.inFlight) {
        TileState& tile = tiles_[size_t(index)];
        if (tile.stage != TileStage::kAssigned) continue;
        std::erase_if(tile.copies, [&](const TileCopy& c) { return c.peer == worker.peer; });
        if (requeue && tile.copies.empty()) Requeue(index);
    }
    worker.inFlight.clear();
    worker.stats.state = state;
    worker.stats.tilesPerSecond = worker.stats.tiles / std::max(1e-9, worker.joined.Seconds());
    retired_.push_back(worker.stats);
    workers_.erase(worker.peer);  // `worker` dangles from here on
}

void Coordinator::CheckLiveness(net::Clock::time_point now) {
    std::vector<Worker*> dead;
    for (auto& [peer, w] : workers_) {
        if (w.liveness.Dead(now)) dead.push_back(&w);
    }
    for (Worker* w : dead) {
        spdlog::warn("farm: render {}: worker {} silent for {:.1f} s: dead; {} tiles requeued",
                     Short(renderId_), w->stats.id, w->liveness.SilentFor(now), w->inFlight.size());
        Retire(*w, "dead", true);
    }
}

void Coordinator::CheckLocalProcesses() {
    for (const LocalWorkers::Exit& exit : local_.Reap()) {
        const std::string how = "local worker pid " + std::to_string(exit.pid) + " " + exit.how;
        localExits_.push_back(how);
        // A local worker that dies need not wait out the heartbeat timeout.
        std::vector<Worker*> gone;
        for (auto& [peer, w] : workers_) {
            if (w.stats.local && w.stats.pid == int(exit.pid)) gone.push_back(&w);
        }
        if (gone.empty()) {
            spdlog::warn("farm: render {}: {}", Short(renderId_), how);
        }
        for (Worker* w : gone) {
            spdlog::warn("farm: render {}: worker {}: {}; {} tiles requeued", Short(renderId_),
                         w->stats.id, how, w->inFlight.size());
            Retire(*w, "dead", true);
        }
    }
}

Status Coordinator::CheckTimeout(net::Clock::time_point now) {
    bool usable = false;
    for (auto& [peer, w] : workers_) usable = usable || !w.banned;
    if (usable) {
        lastUsable_ = now;
        return Status::Ok();
    }
    const bool nobodyCanCome = options_.listen.empty() && local_.running() == 0;
    if (!nobodyCanCome && net::SecondsBetween(lastUsable_, now) <= options_.workerTimeoutSeconds) {
        return Status::Ok();
    }
    std::string message = joinOrder_.empty() ? "no rayfarm-worker joined" : "no usable worker left";
    if (nobodyCanCome) {
        message += " (every local worker has exited and nothing listens for remote ones)";
    } else {
        char seconds[32];
        std::snprintf(seconds, sizeof seconds, "%g", options_.workerTimeoutSeconds);
        message += std::string(" within ") + seconds + " s";
    }
    message += "; " + std::to_string(assembler_.tilesDone()) + " of " +
               std::to_string(layout_.tileCount()) + " tiles done";
    for (const std::string& r : refusals_) message += "; refused: " + r;
    for (const std::string& e : localExits_) message += "; " + e;
    if (!options_.listen.empty() && joinOrder_.empty() && refusals_.empty()) {
        message += "; start workers with: rayfarm-worker --connect tcp://THIS_HOST:PORT";
    }
    return Status::Error(message);
}

void Coordinator::ReleaseAll() {
    proto::Envelope release;
    release.mutable_release()->set_render_id(renderId_);
    for (auto& [peer, w] : workers_) SendTo(peer, release);
    // Let the releases reach remote workers before the socket closes.
    router_.set(zmq::sockopt::linger, 500);
}

FarmProgress Coordinator::Progress() const {
    FarmProgress p;
    p.tilesDone = assembler_.tilesDone();
    p.tileCount = layout_.tileCount();
    p.elapsedSeconds = clock_.Seconds();
    for (const auto& [peer, w] : workers_) {
        if (w.banned) continue;
        ++p.workersAlive;
        WorkerStats s = w.stats;
        s.tilesPerSecond = s.tiles / std::max(1e-9, w.joined.Seconds());
        p.workers.push_back(s);
    }
    return p;
}

void Coordinator::Report(bool final) {
    if (!final && sinceProgress_.Seconds() < 0.25) return;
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
        WritePreview();
    }
}

void Coordinator::WritePreview() {
    // Written beside the target and renamed over it, so a viewer never sees half a file. The
    // temporary name keeps the extension: it picks the format.
    const std::filesystem::path target(options_.previewPath);
    const std::filesystem::path temp =
        target.parent_path() /
        ("." + target.filename().string() + ".partial" + target.extension().string());
    image::WriteOptions write;
    write.metadata["rayfarm:preview"] = std::to_string(assembler_.tilesDone()) + "/" +
                                        std::to_string(layout_.tileCount()) + " tiles";
    Status status = image::WriteImage(temp.string(), assembler_.Preview(Color(0.5f)), write);
    std::error_code error;
    if (status.ok()) std::filesystem::rename(temp, target, error);
    if (!status.ok() || error) {
        spdlog::warn("farm: preview {}: {}", options_.previewPath,
                     status.ok() ? error.message() : status.message());
    }
}

}  // namespace

Expected<FarmOutput> RenderOnFarm(const farm::SceneBundle& bundle,
                                  const render::RenderSettings& settings,
                                  const FarmOptions& options) {
    if (settings.width < 1 || settings.height < 1 || settings.tileSize < 1 ||
        settings.samplesPerAxis < 1) {
        return Status::Error("farm: render settings " + settings.Describe() + " are invalid");
    }
    Coordinator coordinator(bundle, settings, options);
    return coordinator.Run();
}

}  // namespace rayfarm::coordinator
