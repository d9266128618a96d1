#include "worker/worker.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <vector>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "common/farm/convert.h"
#include "common/farm/protocol.h"
#include "common/farm/tile_key.h"
#include "common/net/framing.h"
#include "common/net/heartbeat.h"
#include "common/render/tile_renderer.h"
#include "common/render/world.h"
#include "common/scene/file_source.h"
#include "common/scene/load_scene.h"
#include "common/util/log.h"
#include "common/util/stopwatch.h"

namespace rayfarm::worker {
namespace {

std::atomic<bool> gStopRequested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "RequestStop runs in a signal handler");

// A scene bundle in the cache, and the World built from it on first use. Render threads
// share it; the first one to need the World builds it under `buildMutex`.
struct CachedBundle {
    std::string hash;
    farm::SceneBundle bundle;
    std::mutex buildMutex;
    bool built = false;
    std::unique_ptr<render::World> world;  // set when the build succeeded
    std::string error;                     // why the build failed otherwise
};

struct Job {
    uint64_t renderId = 0;
    int tileIndex = 0;
    int attempt = 0;
    render::RenderSettings settings;
    std::shared_ptr<CachedBundle> bundle;
    uint64_t generation = 0;  // the connection the job came on; stale ones are dropped
};

// Names one copy of a tile, as the coordinator's fencing does.
using JobKey = farm::TileKey;

// Builds the World of a bundle exactly as a local render does: LoadScene + BuildWorld over
// the bundle's bytes.
void BuildWorld(CachedBundle& cached) {
    scene::MemoryFileSource files(cached.bundle.files);
    Expected<scene::Scene> scene =
        scene::LoadScene(cached.bundle.mainFile, cached.bundle.format, files);
    if (!scene.ok()) {
        cached.error = scene.status().message();
        return;
    }
    Expected<render::World> world = render::BuildWorld(*scene, files);
    if (!world.ok()) {
        cached.error = world.status().message();
        return;
    }
    cached.world = std::make_unique<render::World>(std::move(*world));
}

class Worker {
public:
    explicit Worker(const WorkerOptions& options)
        : options_(options),
          heartbeatSeconds_(options.heartbeatSeconds),
          deadAfterSeconds_(options.deadAfterSeconds),
          backoff_(options.initialBackoffSeconds, options.maxBackoffSeconds),
          results_(context_, zmq::socket_type::pull) {
        // One private inproc address per Worker, so several can live in one test process.
        char address[64];
        std::snprintf(address, sizeof address, "inproc://worker-results-%p",
                      static_cast<void*>(this));
        resultsAddress_ = address;
        results_.set(zmq::sockopt::linger, 0);
        results_.bind(resultsAddress_);
    }

    ~Worker() { StopThreads(); }

    int Run();

private:
    // --- the connection (main thread only) ---
    void Connect();
    void Disconnect(bool cancelJobs);
    bool WaitBeforeReconnect(double seconds);  // false when asked to stop meanwhile
    void Handle(const net::Incoming& incoming);
    void HandleJob(const proto::TileJob& job);
    void HandleBundle(const proto::Bundle& bundle);
    void HandleCancel(const proto::CancelTile& cancel);
    void ForwardResults();
    void SendFailure(const farm::TileKey& key, const std::string& message, bool bundleError);
    bool SendToCoordinator(const proto::Envelope& envelope);
    std::shared_ptr<CachedBundle> CacheLookup(const std::string& hash);
    void CacheInsert(std::shared_ptr<CachedBundle> bundle);

    // --- the render threads ---
    void StartThreads();
    void StopThreads();
    void RenderLoop(int threadIndex);
    void Enqueue(Job job);
    uint64_t CancelJobs();                  // drops queued jobs; returns the new generation
    bool TakeCancelled(const JobKey& key);  // true once if the coordinator cancelled it

    WorkerOptions options_;
    zmq::context_t context_;
    std::unique_ptr<zmq::socket_t> dealer_;
    net::WireCounters counters_;
    bool welcomed_ = false;
    std::string workerId_ = "(not joined)";
    double heartbeatSeconds_;
    double deadAfterSeconds_;
    int creditsPerThread_ = 2;
    net::Backoff backoff_;
    std::optional<net::Liveness> coordinator_;
    std::optional<net::HeartbeatTimer> heartbeat_;
    std::optional<int> exitCode_;
    bool reconnectNow_ = false;
    double reconnectDelay_ = 0;

    // Bundles by hash, most recently used first; jobs waiting for a bundle we asked for.
    std::list<std::shared_ptr<CachedBundle>> cache_;
    std::map<std::string, std::vector<proto::TileJob>> waitingForBundle_;

    zmq::socket_t results_;  // render threads push [generation, envelope] here
    std::string resultsAddress_;

    std::mutex mutex_;  // guards queue_, stopping_, generation_, cancelled_
    std::condition_variable jobReady_;
    std::condition_variable cancelledOrStopping_;  // wakes a thread in the test delay
    std::deque<Job> queue_;
    // Cancelled copies that were no longer queued: being rendered (the thread sends
    // TileFailed{cancelled} instead of the pixels) or already answered (the entry stays until
    // the connection's jobs are cancelled; at most one per cancel).
    std::set<JobKey> cancelled_;
    bool stopping_ = false;
    std::atomic<uint64_t> generation_{1};
    std::vector<std::thread> threads_;
};

int Worker::Run() {
    StartThreads();
    Connect();
    while (!exitCode_) {
        if (gStopRequested.load()) {
            if (dealer_ && welcomed_) {
                proto::Envelope bye;
                bye.mutable_goodbye()->set_reason("worker stopped by a signal");
                SendToCoordinator(bye);
                // Let the goodbye leave before the socket closes.
                dealer_->set(zmq::sockopt::linger, 500);
            }
            spdlog::info("worker {}: stopping; queued tiles go back to the coordinator", workerId_);
            Disconnect(true);
            exitCode_ = kExitOk;
            break;
        }
        if (!dealer_) {
            // Released or lost: reconnect after the delay, unless stopped meanwhile.
            if (!WaitBeforeReconnect(reconnectDelay_)) continue;
            Connect();
            if (!dealer_) continue;
        }

        zmq::pollitem_t items[] = {{dealer_->handle(), 0, ZMQ_POLLIN, 0},
                                   {results_.handle(), 0, ZMQ_POLLIN, 0}};
        try {
            zmq::poll(items, 2, std::chrono::milliseconds(100));
        } catch (const zmq::error_t& e) {
            if (e.num() != EINTR) spdlog::warn("worker {}: poll: {}", workerId_, e.what());
        }
        const auto now = net::Clock::now();
        if (items[1].revents & ZMQ_POLLIN) ForwardResults();
        if (items[0].revents & ZMQ_POLLIN) {
            net::Incoming incoming;
            while (dealer_ && !exitCode_ && net::Receive(*dealer_, &incoming, &counters_)) {
                coordinator_->Heard(net::Clock::now());
                if (!incoming.status.ok()) {
                    spdlog::warn("worker {}: from the coordinator: {}", workerId_,
                                 incoming.status.message());
                    proto::Envelope error;
                    error.mutable_protocol_error()->set_message(incoming.status.message());
                    SendToCoordinator(error);
                    continue;
                }
                Handle(incoming);
                if (reconnectNow_) break;
            }
        }
        if (exitCode_) break;
        if (reconnectNow_) {
            reconnectNow_ = false;
            continue;
        }
        if (!dealer_) continue;
        if (heartbeat_->Due(now)) {
            proto::Envelope beat;
            beat.mutable_heartbeat();
            SendToCoordinator(beat);
        }
        if (coordinator_->Dead(now)) {
            reconnectDelay_ = backoff_.Next();
            if (welcomed_) {
                spdlog::warn("worker {}: coordinator silent for {:.1f} s; reconnecting in {:.2f} s",
                             workerId_, coordinator_->SilentFor(now), reconnectDelay_);
            } else {
                spdlog::info("worker: no coordinator at {}; retrying in {:.2f} s", options_.connect,
                             reconnectDelay_);
            }
            Disconnect(true);
        }
    }
    StopThreads();
    return *exitCode_;
}

void Worker::Connect() {
    dealer_ = std::make_unique<zmq::socket_t>(context_, zmq::socket_type::dealer);
    net::ConfigureSocket(*dealer_);
    try {
        dealer_->connect(options_.connect);
    } catch (const zmq::error_t& e) {
        spdlog::error("worker: cannot connect to {}: {}", options_.connect, e.what());
        dealer_.reset();
        exitCode_ = kExitUsage;
        return;
    }
    welcomed_ = false;
    const auto now = net::Clock::now();
    // Until a Welcome, wait for the coordinator as long as a silent one would be tolerated.
    coordinator_.emplace(deadAfterSeconds_, now);
    heartbeat_.emplace(heartbeatSeconds_, now);
    proto::Envelope hello;
    proto::Hello* h = hello.mutable_hello();
    h->set_protocol_version(options_.protocolVersion);
    h->set_build_id(farm::BuildId());
    h->set_host(farm::HostName());
    h->set_pid(int32_t(getpid()));
    h->set_threads(options_.threads);
    h->set_math_variant(options_.mathVariant.empty() ? farm::MathVariant() : options_.mathVariant);
    SendToCoordinator(hello);
    spdlog::debug("worker: hello sent to {}", options_.connect);
}

void Worker::Disconnect(bool cancelJobs) {
    if (cancelJobs) CancelJobs();
    waitingForBundle_.clear();
    dealer_.reset();
    welcomed_ = false;
    workerId_ = "(not joined)";
}

bool Worker::WaitBeforeReconnect(double seconds) {
    util::Stopwatch clock;
    while (clock.Seconds() < seconds) {
        if (gStopRequested.load()) return false;
        // Results of cancelled jobs still arrive; drain them so the threads never block.
        ForwardResults();
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return true;
}

bool Worker::SendToCoordinator(const proto::Envelope& envelope) {
    if (!dealer_) return false;
    bool sent = net::Send(*dealer_, envelope, &counters_);
    if (sent) heartbeat_->Sent(net::Clock::now());
    return sent;
}

void Worker::Handle(const net::Incoming& incoming) {
    const proto::Envelope& e = incoming.envelope;
    switch (e.body_case()) {
        case proto::Envelope::kWelcome: {
            const proto::Welcome& w = e.welcome();
            welcomed_ = true;
            workerId_ = w.worker_id();
            if (w.heartbeat_seconds() > 0) heartbeatSeconds_ = w.heartbeat_seconds();
            if (w.dead_after_seconds() > 0) deadAfterSeconds_ = w.dead_after_seconds();
            if (w.credits_per_thread() > 0) creditsPerThread_ = w.credits_per_thread();
            heartbeat_->SetInterval(heartbeatSeconds_);
            coordinator_->SetDeadAfter(deadAfterSeconds_);
            backoff_.Reset();
            if (w.build_id() != farm::BuildId()) {
                spdlog::warn(
                    "worker {}: coordinator build {} differs from this build {}; "
                    "images may not be bit-identical",
                    workerId_, w.build_id(), farm::BuildId());
            }
            spdlog::info("worker {}: joined the coordinator at {} ({} threads)", workerId_,
                         options_.connect, options_.threads);
            proto::Envelope credit;
            credit.mutable_credit()->set_count(options_.threads * creditsPerThread_);
            SendToCoordinator(credit);
            break;
        }
        case proto::Envelope::kRefused:
            spdlog::error("worker: the coordinator at {} refused this worker: {}", options_.connect,
                          e.refused().reason());
            Disconnect(true);
            exitCode_ = kExitRefused;
            break;
        case proto::Envelope::kHeartbeat:
            break;
        case proto::Envelope::kTileJob:
            if (!welcomed_) {
                spdlog::warn("worker: tile job before a welcome; ignored");
                break;
            }
            HandleJob(e.tile_job());
            break;
        case proto::Envelope::kCancelTile:
            HandleCancel(e.cancel_tile());
            break;
        case proto::Envelope::kBundle:
            HandleBundle(e.bundle());
            break;
        case proto::Envelope::kRelease:
            if (options_.once) {
                spdlog::info("worker {}: render {:08x} over; exiting (--once)", workerId_,
                             e.release().render_id() & 0xffffffffu);
                Disconnect(true);
                exitCode_ = kExitOk;
            } else {
                spdlog::info("worker {}: render {:08x} over; waiting for the next one", workerId_,
                             e.release().render_id() & 0xffffffffu);
                Disconnect(true);
                backoff_.Reset();
                // The coordinator that released us is closing down: give it time to go.
                reconnectDelay_ = 1.0;
                reconnectNow_ = true;
            }
            break;
        case proto::Envelope::kProtocolError:
            spdlog::warn("worker {}: coordinator says: {}", workerId_,
                         e.protocol_error().message());
            if (e.protocol_error().reconnect()) {
                Disconnect(true);
                reconnectDelay_ = 0;
                reconnectNow_ = true;
            }
            break;
        default:
            spdlog::warn("worker {}: unexpected {} from the coordinator; ignored", workerId_,
                         net::BodyName(e));
            break;
    }
}

void Worker::HandleJob(const proto::TileJob& job) {
    Expected<render::RenderSettings> settings = farm::FromProto(job.settings());
    if (!settings.ok()) {
        spdlog::warn("worker {}: {}: {}", workerId_, farm::Describe(farm::FromProto(job.key())),
                     settings.status().message());
        SendFailure(farm::FromProto(job.key()), settings.status().message(), false);
        return;
    }
    std::shared_ptr<CachedBundle> bundle = CacheLookup(job.bundle_hash());
    if (!bundle) {
        auto& waiting = waitingForBundle_[job.bundle_hash()];
        if (waiting.empty()) {
            spdlog::info("worker {}: fetching scene bundle {}", workerId_, job.bundle_hash());
            proto::Envelope request;
            request.mutable_bundle_request()->set_hash(job.bundle_hash());
            SendToCoordinator(request);
        }
        waiting.push_back(job);
        return;
    }
    Job j;
    j.renderId = job.key().render_id();
    j.tileIndex = job.key().tile_index();
    j.attempt = job.key().attempt();
    j.settings = *settings;
    j.bundle = std::move(bundle);
    j.generation = generation_.load();
    Enqueue(std::move(j));
}

void Worker::HandleBundle(const proto::Bundle& message) {
    auto waiting = waitingForBundle_.find(message.hash());
    if (waiting == waitingForBundle_.end()) {
        spdlog::warn("worker {}: scene bundle {} that nobody asked for; ignored", workerId_,
                     message.hash());
        return;
    }
    std::vector<proto::TileJob> jobs = std::move(waiting->second);
    waitingForBundle_.erase(waiting);
    Expected<farm::SceneBundle> bundle = farm::FromProto(message);
    if (!bundle.ok()) {
        spdlog::error("worker {}: {}", workerId_, bundle.status().message());
        for (const proto::TileJob& job : jobs) {
            SendFailure(farm::FromProto(job.key()), bundle.status().message(), true);
        }
        return;
    }
    auto cached = std::make_shared<CachedBundle>();
    cached->hash = message.hash();
    cached->bundle = std::move(*bundle);
    spdlog::info("worker {}: scene bundle {} received ({} files)", workerId_, cached->hash,
                 cached->bundle.files.size());
    CacheInsert(cached);
    for (const proto::TileJob& job : jobs) HandleJob(job);
}

std::shared_ptr<CachedBundle> Worker::CacheLookup(const std::string& hash) {
    for (auto it = cache_.begin(); it != cache_.end(); ++it) {
        if ((*it)->hash == hash) {
            cache_.splice(cache_.begin(), cache_, it);  // most recently used first
            return cache_.front();
        }
    }
    return nullptr;
}

void Worker::CacheInsert(std::shared_ptr<CachedBundle> bundle) {
    cache_.push_front(std::move(bundle));
    // Jobs in flight hold their bundle by shared_ptr, so evicting never pulls a World from
    // under a render thread.
    while (cache_.size() > std::max<size_t>(1, options_.bundleCacheSize)) cache_.pop_back();
}

void Worker::HandleCancel(const proto::CancelTile& cancel) {
    const JobKey key = farm::FromProto(cancel.key());
    const std::string name = farm::Describe(key);
    bool dropped = false;
    // Still waiting for its bundle: forget it.
    for (auto& [hash, jobs] : waitingForBundle_) {
        auto it = std::find_if(jobs.begin(), jobs.end(), [&](const proto::TileJob& j) {
            return farm::FromProto(j.key()) == key;
        });
        if (it != jobs.end()) {
            jobs.erase(it);
            dropped = true;
            break;
        }
    }
    if (!dropped) {
        std::lock_guard lock(mutex_);
        auto it = std::find_if(queue_.begin(), queue_.end(), [&](const Job& j) {
            return JobKey{j.renderId, j.tileIndex, j.attempt} == key;
        });
        if (it != queue_.end()) {
            queue_.erase(it);
            dropped = true;
        } else {
            cancelled_.insert(key);
        }
    }
    if (dropped) {
        spdlog::info("worker {}: {} cancelled before it started", workerId_, name);
        // The answer returns the job's credit: the coordinator counts one answer per job.
        SendToCoordinator(farm::TileFailedMessage(key, "cancelled", farm::TileFailure::kCancelled));
    } else {
        spdlog::info("worker {}: {} cancelled while rendering (or already sent)", workerId_, name);
        cancelledOrStopping_.notify_all();
    }
}

void Worker::SendFailure(const farm::TileKey& key, const std::string& message, bool bundleError) {
    SendToCoordinator(farm::TileFailedMessage(
        key, message, bundleError ? farm::TileFailure::kBundle : farm::TileFailure::kTile));
}

void Worker::ForwardResults() {
    std::vector<zmq::message_t> parts;
    for (;;) {
        parts.clear();
        std::optional<size_t> count;
        try {
            count =
                zmq::recv_multipart(results_, std::back_inserter(parts), zmq::recv_flags::dontwait);
        } catch (const zmq::error_t&) {
            return;
        }
        if (!count) return;
        RAYFARM_CHECK(parts.size() == 2 && parts[0].size() == sizeof(uint64_t));
        uint64_t generation = 0;
        std::memcpy(&generation, parts[0].data(), sizeof generation);
        // A result of a job from an earlier connection would hand the coordinator a credit it
        // never gave, and its tile has been requeued anyway.
        if (generation != generation_.load() || !dealer_ || !welcomed_) continue;
        try {
            const size_t size = parts[1].size();
            if (dealer_->send(parts[1], zmq::send_flags::dontwait)) {
                counters_.sent += size;
                ++counters_.messagesSent;
                heartbeat_->Sent(net::Clock::now());
            }
        } catch (const zmq::error_t& e) {
            spdlog::warn("worker {}: cannot send a result: {}", workerId_, e.what());
        }
    }
}

void Worker::StartThreads() {
    for (int i = 0; i < std::max(1, options_.threads); ++i) {
        threads_.emplace_back([this, i] { RenderLoop(i); });
    }
}

void Worker::StopThreads() {
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
        queue_.clear();
    }
    jobReady_.notify_all();
    cancelledOrStopping_.notify_all();
    for (std::thread& t : threads_) t.join();
    threads_.clear();
}

void Worker::Enqueue(Job job) {
    {
        std::lock_guard lock(mutex_);
        queue_.push_back(std::move(job));
    }
    jobReady_.notify_one();
}

uint64_t Worker::CancelJobs() {
    std::lock_guard lock(mutex_);
    queue_.clear();
    cancelled_.clear();  // answers of the old generation are dropped anyway
    return ++generation_;
}

bool Worker::TakeCancelled(const JobKey& key) {
    std::lock_guard lock(mutex_);
    return cancelled_.erase(key) > 0;
}

void Worker::RenderLoop(int threadIndex) {
    zmq::socket_t push(context_, zmq::socket_type::push);
    push.set(zmq::sockopt::linger, 0);
    push.connect(resultsAddress_);

    // The renderer of the last job, reused while bundle and settings stay the same (its
    // scratch buffer makes the sample loop allocation-free).
    std::shared_ptr<CachedBundle> rendererBundle;
    render::RenderSettings rendererSettings;
    std::unique_ptr<render::TileRenderer> renderer;

    auto sendEnvelope = [&](uint64_t generation, const proto::Envelope& envelope) {
        zmq::message_t frame(envelope.ByteSizeLong());
        envelope.SerializeToArray(frame.data(), int(frame.size()));
        push.send(zmq::buffer(&generation, sizeof generation), zmq::send_flags::sndmore);
        push.send(frame, zmq::send_flags::none);
    };
    auto fail = [&](const Job& job, const std::string& message, bool bundleError) {
        sendEnvelope(job.generation,
                     farm::TileFailedMessage(
                         farm::TileKey{job.renderId, job.tileIndex, job.attempt}, message,
                         bundleError ? farm::TileFailure::kBundle : farm::TileFailure::kTile));
    };

    for (;;) {
        Job job;
        {
            std::unique_lock lock(mutex_);
            jobReady_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
            if (stopping_) return;
            job = std::move(queue_.front());
            queue_.pop_front();
        }
        if (job.generation != generation_.load()) continue;
        CachedBundle& cached = *job.bundle;
        {
            std::lock_guard build(cached.buildMutex);
            if (!cached.built) {
                util::Stopwatch clock;
                BuildWorld(cached);
                cached.built = true;
                if (cached.world) {
                    spdlog::info("worker thread {}: scene {} (bundle {}) ready in {:.2f} s",
                                 threadIndex, cached.bundle.mainFile, cached.hash, clock.Seconds());
                }
            }
        }
        if (!cached.world) {
            spdlog::error("worker: {}: cannot load the scene bundle: {}",
                          farm::Describe(JobKey{job.renderId, job.tileIndex, job.attempt}),
                          cached.error);
            fail(job, cached.error, true);
            continue;
        }
        if (!renderer || rendererBundle != job.bundle ||
            !farm::SameSettings(rendererSettings, job.settings)) {
            renderer = std::make_unique<render::TileRenderer>(*cached.world, job.settings);
            rendererBundle = job.bundle;
            rendererSettings = job.settings;
        }
        if (job.tileIndex < 0 || job.tileIndex >= renderer->layout().tileCount()) {
            fail(job,
                 "tile index " + std::to_string(job.tileIndex) + " out of range (" +
                     std::to_string(renderer->layout().tileCount()) + " tiles)",
                 false);
            continue;
        }
        if (options_.failEveryTile) {
            fail(job, "injected failure (--test-fail-every-tile)", false);
            continue;
        }
        render::TileResult result = renderer->Render(job.tileIndex);
        const JobKey key{job.renderId, job.tileIndex, job.attempt};
        if (options_.tileDelayMs > 0) {
            // A cancel or a stop ends the delay early, so a worker made to hang (a huge delay)
            // still answers its cancels and exits promptly.
            std::unique_lock lock(mutex_);
            cancelledOrStopping_.wait_for(lock, std::chrono::milliseconds(options_.tileDelayMs),
                                          [&] { return stopping_ || cancelled_.count(key) > 0; });
            if (stopping_) return;
        }
        // Cancelled meanwhile: the pixels are not wanted (another copy won); a short answer
        // returns the credit without shipping them.
        if (TakeCancelled(key)) {
            sendEnvelope(
                job.generation,
                farm::TileFailedMessage(farm::TileKey{job.renderId, job.tileIndex, job.attempt},
                                        "cancelled", farm::TileFailure::kCancelled));
            continue;
        }
        proto::Envelope envelope;
        proto::TileResult* r = envelope.mutable_tile_result();
        farm::ToProto(result, farm::TileKey{job.renderId, job.tileIndex, job.attempt}, r);
        sendEnvelope(job.generation, envelope);
    }
}

}  // namespace

int RunWorker(const WorkerOptions& options) {
    Worker worker(options);
    return worker.Run();
}

void RequestStop() { gStopRequested.store(true); }

}  // namespace rayfarm::worker
