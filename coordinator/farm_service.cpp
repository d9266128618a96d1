#include "coordinator/farm_service.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "common/farm/convert.h"
#include "common/farm/message_size.h"
#include "common/farm/peer_text.h"
#include "common/scene/load_scene.h"
#include "common/util/log.h"
#include "coordinator/farm_coordinator.h"
#include "coordinator/reload_signal.h"
#include "coordinator/stop_signals.h"

// The service's side of the broker: the store's jobs onto the board, their accepted tiles into
// the store, and their ends back into it. The store is the truth: the HTTP API changes jobs
// there, and this loop follows; after a restart it is all this loop starts from.

namespace rayfarm::coordinator {
namespace {

Expected<scene::SceneFormat> FormatNamed(const std::string& name) {
    if (name == "sdl") return scene::SceneFormat::kSdl;
    if (name == "nff") return scene::SceneFormat::kNff;
    return Status::Error("unknown scene format \"" + farm::PeerText(name) + "\"");
}

}  // namespace

Status Coordinator::Serve() {
    const StopSignals stopSignals;
    Status status = Start();
    std::optional<ReloadSignal> reloadSignal;
    if (status.ok() && authenticator_) reloadSignal.emplace();
    if (status.ok()) status = Reconcile(true);
    if (status.ok()) PublishStatus(true);
    if (status.ok()) status = Loop();
    PublishStatus(true);  // what the last moments did, for whoever reads it after
    ReportGate();
    ReleaseAll();
    local_.Stop(kLocalWorkerGraceSeconds, ReleasedLocalWorkers());
    if (const int signal = StopSignals::Received()) {
        spdlog::info("farm: service: stopped by signal {}; every accepted tile is in {}", signal,
                     service_->store->path().empty() ? "memory" : service_->store->path());
    }
    return status;
}

std::chrono::milliseconds Coordinator::ServicePoll(std::chrono::milliseconds longest) const {
    if (!storeChanged_) return longest;
    // A change waits for the reads' spacing only: the poll ends when it is over.
    const double left = service_->rules.minSecondsBetweenReads - sinceReconcile_.Seconds();
    return std::clamp(std::chrono::milliseconds(int64_t(std::ceil(left * 1000))),
                      std::chrono::milliseconds(0), longest);
}

Status Coordinator::Reconcile(bool force) {
    if (service_->jobsChanged && service_->jobsChanged->Take()) storeChanged_ = true;
    const double since = sinceReconcile_.Seconds();
    const bool changed = storeChanged_ && since >= service_->rules.minSecondsBetweenReads;
    if (!force && !changed && since < service_->rules.readStoreSeconds) return Status::Ok();
    sinceReconcile_.Restart();
    storeChanged_ = false;
    service::JobStore& store = *service_->store;

    // The jobs on the board follow the store: pause, resume, cancel, priority.
    std::vector<uint64_t> onBoard;
    for (const auto& [id, job] : jobs_) onBoard.push_back(id);
    for (uint64_t renderId : onBoard) {
        RenderJob& job = *jobs_.at(renderId);
        Expected<std::optional<service::Job>> stored = store.GetJob(*job.serviceJob);
        if (!stored.ok()) return stored.status();
        if (!*stored) {
            DropJob(renderId);
            continue;
        }
        const service::JobSummary& s = (*stored)->summary;
        if (s.priority != job.storedPriority) {
            board_.SetPriority(renderId,
                               int(std::clamp<int64_t>(s.priority, INT32_MIN, INT32_MAX)));
            job.storedPriority = s.priority;
        }
        if (s.state == job.storedState) continue;
        job.storedState = s.state;
        switch (s.state) {
            case service::JobState::kPaused:
                board_.Pause(renderId);
                break;
            case service::JobState::kQueued:
                // Resumed: runnable again, and running as soon as the board has it.
                board_.Resume(renderId);
                if (Expected<service::Outcome> o =
                        store.SetState(*job.serviceJob, service::JobState::kRunning, "resumed");
                    !o.ok()) {
                    return o.status();
                }
                job.storedState = service::JobState::kRunning;
                EmitEvent("job", job.serviceJob, "", "running");
                break;
            case service::JobState::kCanceled:
            case service::JobState::kDone:
            case service::JobState::kFailed:
                spdlog::info("farm: service: job {} {}: its copies in flight are cancelled",
                             *job.serviceJob, service::JobStateName(s.state));
                DropJob(renderId);
                break;
            case service::JobState::kRunning:
                break;
        }
    }

    // New work: the runnable jobs not on the board, highest priority first, while there is
    // room; a job of higher priority than one on the board takes its place (that one keeps
    // its recorded tiles in the store and comes back when there is room again).
    Expected<std::vector<service::JobSummary>> runnable = store.RunnableJobs();
    if (!runnable.ok()) return runnable.status();
    for (const service::JobSummary& s : *runnable) {
        if (renderIdOfJob_.count(s.id) || unloadable_.count(s.id)) continue;
        int active = 0;
        RenderJob* lowest = nullptr;
        for (auto& [id, job] : jobs_) {
            if (job->storedState == service::JobState::kPaused) continue;
            ++active;
            if (!lowest || job->storedPriority < lowest->storedPriority) lowest = job.get();
        }
        if (active >= service_->rules.maxActiveJobs) {
            // Sorted by priority: no later job can displace one either.
            if (!lowest || lowest->storedPriority >= s.priority) break;
            spdlog::info("farm: service: job {} (priority {}) makes room for job {} (priority {})",
                         *lowest->serviceJob, lowest->storedPriority, s.id, s.priority);
            DropJob(lowest->renderId);
        }
        RAYFARM_RETURN_IF_ERROR(LoadJob(s));
    }
    return Status::Ok();
}

Status Coordinator::LoadJob(const service::JobSummary& summary) {
    service::JobStore& store = *service_->store;
    const service::JobId id = summary.id;
    // A job that cannot run fails in the store with the reason, for its owner to read.
    auto fail = [&](const std::string& why) -> Status {
        spdlog::warn("farm: service: job {} fails: {}", id, why);
        unloadable_.insert(id);
        if (summary.state == service::JobState::kQueued) {
            Expected<service::Outcome> o = store.SetState(id, service::JobState::kRunning);
            if (!o.ok()) return o.status();
        }
        Expected<service::Outcome> o = store.SetState(id, service::JobState::kFailed, why);
        if (!o.ok()) return o.status();
        EmitEvent("job", id, "", "failed");
        return Status::Ok();
    };
    Expected<std::optional<service::Job>> stored = store.GetJob(id);
    if (!stored.ok()) return stored.status();
    if (!*stored) return Status::Ok();  // gone meanwhile
    const service::Job& job = **stored;

    proto::RenderSettings settingsMessage;
    if (!settingsMessage.ParseFromString(job.settings)) return fail("its settings do not parse");
    Expected<render::RenderSettings> settings = farm::FromProto(settingsMessage);
    if (!settings.ok()) return fail(settings.status().message());
    const int64_t largest = farm::LargestWorkerMessageBytes(*settings);
    if (largest > service_->rules.maxWorkerMessageBytes) {
        return fail("a tile's result would take " + std::to_string(largest >> 20) +
                    " MiB, above the service's bound of " +
                    std::to_string(service_->rules.maxWorkerMessageBytes >> 20) +
                    " MiB: submit it with smaller tiles");
    }
    auto bundle = std::make_shared<farm::SceneBundle>();
    bundle->mainFile = job.bundle.mainFile;
    Expected<scene::SceneFormat> format = FormatNamed(job.bundle.format);
    if (!format.ok()) return fail(format.status().message());
    bundle->format = *format;
    for (const service::BundleFile& file : job.bundle.files) {
        Expected<std::optional<std::string>> bytes = store.GetBlob(file.hash);
        if (!bytes.ok()) return bytes.status();
        if (!*bytes) return fail("its file " + file.name + " (blob " + file.hash + ") is missing");
        bundle->files[file.name] = std::move(**bytes);
    }

    const uint64_t renderId = NewRenderId();
    RenderJob& added = AddJob(std::move(bundle), *settings, renderId,
                              int(std::clamp<int64_t>(summary.priority, INT32_MIN, INT32_MAX)));
    added.serviceJob = id;
    added.storedState = summary.state;
    added.storedPriority = summary.priority;
    renderIdOfJob_[id] = renderId;
    // A scene submitted again is not parsed again (its blobs are still read: the workers
    // need them).
    const std::string parsedKey = ParsedBundles::KeyOf(job.bundle);
    if (Status prepared = Prepare(added, parsedBundles_.LightsOf(parsedKey)); !prepared.ok()) {
        DropJob(renderId);
        return fail(prepared.message());
    }
    parsedBundles_.Remember(parsedKey, added.sceneLights);
    RAYFARM_RETURN_IF_ERROR(RestoreTiles(added));
    if (summary.state == service::JobState::kPaused) {
        board_.Pause(renderId);
    } else if (summary.state == service::JobState::kQueued) {
        Expected<service::Outcome> o = store.SetState(id, service::JobState::kRunning, "started");
        if (!o.ok()) return o.status();
        added.storedState = service::JobState::kRunning;
        EmitEvent("job", id, "", "running");
    }
    spdlog::info("farm: service: job {} \"{}\" on the board as render {}: {} tiles, {} done", id,
                 farm::PeerText(summary.name), added.Short(), added.layout.tileCount(),
                 added.tilesReused);
    return Status::Ok();
}

Status Coordinator::RestoreTiles(RenderJob& job) {
    // The recorded tiles go into the image as they are and are not dealt again. One that no
    // longer reads (it cannot be, short of a damaged store) is taken out and rendered again.
    std::vector<int64_t> unreadable;
    Status walked = service_->store->ForEachTile(
        *job.serviceJob, [&](const service::AcceptedTile& tile) -> Status {
            proto::TileResult message;
            Expected<render::TileResult> result = Status::Error("does not parse");
            if (message.ParseFromString(tile.result)) result = farm::FromProto(message);
            bool accepted = false;
            if (result.ok() && result->tileIndex == tile.index &&
                job.assembler.CheckShape(*result).ok() &&
                job.assembler.Add(*result, &accepted).ok() && accepted) {
                job.book.MarkDone(int(tile.index));
                ++job.tilesReused;
            } else {
                unreadable.push_back(tile.index);
            }
            return Status::Ok();
        });
    RAYFARM_RETURN_IF_ERROR(walked);
    for (int64_t index : unreadable) {
        spdlog::warn("farm: service: job {}: recorded tile {} does not read; rendered again",
                     *job.serviceJob, index);
        Expected<service::Outcome> o = service_->store->DiscardTile(*job.serviceJob, index);
        if (!o.ok()) return o.status();
    }
    return Status::Ok();
}

void Coordinator::Record(RenderJob& job, int tileIndex, const proto::TileResult& message,
                         const std::string& worker) {
    if (!job.serviceJob) return;
    ++tilesAccepted_;
    job.tilesByWorker[worker] += 1;
    job.rays += farm::FromProto(message.rays()).total();
    Expected<service::Outcome> recorded = service_->store->RecordTile(
        *job.serviceJob, tileIndex, message.SerializeAsString(), worker);
    if (!recorded.ok()) {
        // A tile the store could not keep must not count: the service stops, and when it
        // starts again the job continues from what the store has.
        fatal_ = recorded.status();
        return;
    }
    EmitEvent("tile", job.serviceJob, worker, std::to_string(tileIndex));
}

void Coordinator::Unrecord(RenderJob& job, int tileIndex) {
    if (!job.serviceJob) return;
    Expected<service::Outcome> discarded = service_->store->DiscardTile(*job.serviceJob, tileIndex);
    if (!discarded.ok()) fatal_ = discarded.status();
}

Status Coordinator::FinishJobs() {
    if (fatal_) return *fatal_;
    std::vector<uint64_t> ids;
    for (const auto& [id, job] : jobs_) ids.push_back(id);
    for (uint64_t renderId : ids) {
        RenderJob& job = *jobs_.at(renderId);
        const service::JobId id = *job.serviceJob;
        if (job.storedState == service::JobState::kPaused) {
            // Once its copies in flight are back, a paused job leaves the board: the store
            // keeps its tiles and a resume loads it again, so paused jobs hold no memory
            // however many there are.
            if (job.book.InFlight() == 0 && job.held.empty()) DropJob(renderId);
            continue;
        }
        std::optional<service::JobState> end;
        std::string reason;
        if (auto failed = failedReasons_.find(renderId); failed != failedReasons_.end()) {
            end = service::JobState::kFailed;
            reason = failed->second;
        } else if (board_.StateOf(renderId) == JobState::kFailed) {
            end = service::JobState::kFailed;
            reason = "a tile failed too often (the service's log names it)";
        } else if (job.assembler.Complete() && job.held.empty() &&
                   job.storedState == service::JobState::kRunning) {
            end = service::JobState::kDone;
            reason = std::to_string(job.layout.tileCount()) + " tiles";
        }
        if (!end) continue;
        Expected<service::Outcome> o = service_->store->SetState(id, *end, reason);
        if (!o.ok()) return o.status();
        spdlog::info("farm: service: job {} {} ({}; {:.1f} s on the board)", id,
                     service::JobStateName(*end), farm::PeerText(reason), job.clock.Seconds());
        EmitEvent("job", id, "", std::string(service::JobStateName(*end)));
        DropJob(renderId);
    }
    return Status::Ok();
}

void Coordinator::DropJob(uint64_t renderId) {
    auto it = jobs_.find(renderId);
    if (it == jobs_.end()) return;
    // Its copies in flight are cancelled (the orders go out at the next send), and answers
    // that still come are fenced: the board no longer knows the job.
    board_.Cancel(renderId, "the job left the board");
    board_.Forget(renderId);
    if (it->second->serviceJob) renderIdOfJob_.erase(*it->second->serviceJob);
    failedReasons_.erase(renderId);
    jobs_.erase(it);
}

void Coordinator::EmitEvent(const std::string& kind, std::optional<service::JobId> job,
                            const std::string& worker, const std::string& detail) {
    if (!service_ || !service_->status) return;
    service_->status->Emit(service::FarmEvent{0, kind, job, worker, detail});
}

void Coordinator::PublishStatus(bool force) {
    if (!service_->status) return;
    if (!force && sinceStatus_.Seconds() < service_->rules.statusSeconds) return;
    sinceStatus_.Restart();
    const auto now = net::Clock::now();
    service::FarmStatus status;
    for (const auto& [peer, w] : workers_) {
        service::WorkerStatus s;
        s.id = w.stats.id;
        s.keyName = w.keyName;
        s.host = w.stats.host;
        s.pid = w.stats.pid;
        s.threads = w.stats.threads;
        s.tiles = w.stats.tiles;
        const double connected = std::max(1e-9, w.joined.Seconds());
        s.tilesPerSecond = w.stats.tiles / connected;
        s.raysPerSecond = double(w.stats.rays.total()) / connected;
        s.secondsSinceHeard = w.liveness.SilentFor(now);
        s.state = "idle";
        for (const auto& [id, job] : jobs_) {
            if (job->book.Blocked(peer)) {
                s.state = "blocked";
                s.reason = "blocked for job " + std::to_string(*job->serviceJob);
            }
            if (job->book.InFlight(peer) > 0) {
                s.state = "working";
                s.job = job->serviceJob;
                break;
            }
        }
        if (s.state != "blocked") ++status.workersAlive;
        status.tilesPerSecond += s.tilesPerSecond;
        status.raysPerSecond += s.raysPerSecond;
        status.workers.push_back(std::move(s));
    }
    for (auto it = retired_.rbegin(); it != retired_.rend(); ++it) {
        service::WorkerStatus s;
        s.id = it->id;
        s.host = it->host;
        s.pid = it->pid;
        s.threads = it->threads;
        s.state = it->state;
        s.tiles = it->tiles;
        s.tilesPerSecond = it->tilesPerSecond;
        status.workers.push_back(std::move(s));
    }
    for (const auto& [renderId, job] : jobs_) {
        service::JobActivity a;
        a.id = *job->serviceJob;
        for (const auto& [peer, w] : workers_) {
            if (job->book.InFlight(peer) > 0) ++a.workers;
        }
        a.elapsedSeconds = job->clock.Seconds();
        const int64_t done = job->assembler.tilesDone() - job->tilesReused;
        a.tilesPerSecond = done / std::max(1e-9, a.elapsedSeconds);
        a.raysPerSecond = double(job->rays) / std::max(1e-9, a.elapsedSeconds);
        if (a.tilesPerSecond > 0) {
            a.etaSeconds =
                (job->layout.tileCount() - job->assembler.tilesDone()) / a.tilesPerSecond;
        }
        a.tilesByWorker = job->tilesByWorker;
        status.jobs.push_back(std::move(a));
    }
    std::sort(status.jobs.begin(), status.jobs.end(),
              [](const auto& a, const auto& b) { return a.id < b.id; });
    status.tilesAccepted = tilesAccepted_;
    status.bytesReceived = counters_.received;
    status.bytesSent = counters_.sent;
    status.uptimeSeconds = clock_.Seconds();
    service_->status->Publish(std::move(status));
}

Status ServeFarm(service::JobStore& store, service::FarmStatusBoard& status,
                 const FarmOptions& options, const ServeOptions& serve,
                 const util::Wakeup* jobsChanged, const std::atomic<bool>* stop) {
    if (serve.maxActiveJobs < 1) return Status::Error("farm: the service needs room for a job");
    Coordinator coordinator(options, ServiceLink{&store, &status, jobsChanged, stop, serve});
    return coordinator.Serve();
}

}  // namespace rayfarm::coordinator
