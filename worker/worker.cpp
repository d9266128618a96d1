#include "worker/worker.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <optional>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "common/farm/convert.h"
#include "common/farm/peer_text.h"
#include "common/farm/protocol.h"
#include "common/farm/tile_key.h"
#include "common/net/curve_sockets.h"
#include "common/net/framing.h"
#include "common/net/heartbeat.h"
#include "common/util/log.h"
#include "common/util/stopwatch.h"
#include "worker/bundle_cache.h"
#include "worker/bundle_fetches.h"
#include "worker/job_queue.h"
#include "worker/render_thread.h"
#include "worker/result_channel.h"

namespace rayfarm::worker {
namespace {

std::atomic<bool> gStopRequested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "RequestStop runs in a signal handler");

constexpr const char* kNotJoined = "(not joined)";  // the worker id until a Welcome names us

JobLimits LimitsOf(const WorkerOptions& options) {
    JobLimits limits = options.limits;
    if (limits.maxTileBytes == 0) limits.maxTileBytes = DefaultMaxTileBytes(options.threads);
    return limits;
}

// The connection to a coordinator, on the main thread: hello, welcome, heartbeats and
// reconnects; jobs go to the render threads through the queue, their answers come back on
// the result channel and are forwarded.
class Worker {
public:
    explicit Worker(const WorkerOptions& options)
        : options_(options),
          heartbeatSeconds_(options.heartbeatSeconds),
          deadAfterSeconds_(options.deadAfterSeconds),
          backoff_(options.initialBackoffSeconds, options.maxBackoffSeconds),
          limits_(LimitsOf(options)),
          cache_(options.bundleCacheSize),
          results_(context_) {}

    ~Worker() { StopThreads(); }

    int Run();

private:
    // --- the connection ---
    void Connect();
    void SendHello();
    void Disconnect();
    bool Reconnect();                          // false when no connection came of it
    bool WaitBeforeReconnect(double seconds);  // false when asked to stop meanwhile
    void StopOnRequest();
    void PollOnce();
    void ReceiveMessages();
    void KeepAlive(net::Clock::time_point now);
    bool SendToCoordinator(const proto::Envelope& envelope);
    void ForwardResults();

    // --- the coordinator's messages ---
    void Handle(const net::Incoming& incoming);
    void HandleWelcome(const proto::Welcome& welcome);
    void HandleRefused(const proto::Refused& refused);
    void HandleRelease(const proto::Release& release);
    void HandleProtocolError(const proto::ProtocolError& error);
    void HandleJob(const proto::TileJob& job);
    void HandleBundle(const proto::Bundle& bundle);
    void HandleCancel(const proto::CancelTile& cancel);

    // --- the render threads ---
    void StartThreads();
    void StopThreads();

    WorkerOptions options_;
    zmq::context_t context_;
    std::unique_ptr<zmq::socket_t> dealer_;
    net::WireCounters counters_;
    bool welcomed_ = false;
    bool joinedOnce_ = false;  // some coordinator welcomed us (a --once worker's render began)
    std::string workerId_ = kNotJoined;
    double heartbeatSeconds_;
    double deadAfterSeconds_;
    int creditsPerThread_ = 2;
    net::Backoff backoff_;
    std::optional<net::Liveness> coordinator_;
    std::optional<net::HeartbeatTimer> heartbeat_;
    std::optional<int> exitCode_;
    bool reconnectNow_ = false;
    double reconnectDelay_ = 0;
    const JobLimits limits_;

    BundleCache cache_;
    BundleFetches fetches_;
    JobQueue queue_;
    ResultChannel results_;
    std::vector<std::thread> threads_;
};

int Worker::Run() {
    StartThreads();
    Connect();
    while (!exitCode_) {
        if (gStopRequested.load()) {
            StopOnRequest();
            break;
        }
        // Released or lost: reconnect after the delay, unless stopped meanwhile.
        if (!dealer_ && !Reconnect()) continue;
        PollOnce();
    }
    StopThreads();
    return *exitCode_;
}

void Worker::StopOnRequest() {
    if (dealer_ && welcomed_) {
        proto::Envelope bye;
        bye.mutable_goodbye()->set_reason("worker stopped by a signal");
        SendToCoordinator(bye);
        // Let the goodbye leave before the socket closes.
        dealer_->set(zmq::sockopt::linger, 500);
    }
    spdlog::info("worker {}: stopping; queued tiles go back to the coordinator", workerId_);
    Disconnect();
    exitCode_ = kExitOk;
}

bool Worker::Reconnect() {
    if (!WaitBeforeReconnect(reconnectDelay_)) return false;
    Connect();
    return dealer_ != nullptr;
}

// One turn of the loop: forward the render threads' answers, handle what the coordinator
// sent, then keep the connection alive.
void Worker::PollOnce() {
    zmq::pollitem_t items[] = {{dealer_->handle(), 0, ZMQ_POLLIN, 0},
                               {results_.socket().handle(), 0, ZMQ_POLLIN, 0}};
    try {
        zmq::poll(items, 2, std::chrono::milliseconds(100));
    } catch (const zmq::error_t& e) {
        if (e.num() != EINTR) spdlog::warn("worker {}: poll: {}", workerId_, e.what());
    }
    const auto now = net::Clock::now();
    if (items[1].revents & ZMQ_POLLIN) ForwardResults();
    if (items[0].revents & ZMQ_POLLIN) ReceiveMessages();
    if (exitCode_) return;
    if (reconnectNow_) {
        reconnectNow_ = false;
        return;
    }
    if (dealer_) KeepAlive(now);
}

void Worker::ReceiveMessages() {
    net::Incoming incoming;
    while (dealer_ && !exitCode_ && net::Receive(*dealer_, &incoming, &counters_)) {
        coordinator_->Heard(net::Clock::now());
        if (!incoming.status.ok()) {
            // Logged and answered, never fatal: the coordinator may be another build.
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

void Worker::KeepAlive(net::Clock::time_point now) {
    if (heartbeat_->Due(now)) {
        proto::Envelope beat;
        beat.mutable_heartbeat();
        SendToCoordinator(beat);
    }
    if (!coordinator_->Dead(now)) return;
    if (options_.once && joinedOnce_) {
        // No Release will come: a --once worker must not outlive its render by hours.
        spdlog::warn(
            "worker {}: coordinator silent for {:.1f} s, past its liveness window; "
            "exiting (--once)",
            workerId_, coordinator_->SilentFor(now));
        Disconnect();
        exitCode_ = kExitCoordinatorLost;
        return;
    }
    reconnectDelay_ = backoff_.Next();
    if (welcomed_) {
        spdlog::warn("worker {}: coordinator silent for {:.1f} s; reconnecting in {:.2f} s",
                     workerId_, coordinator_->SilentFor(now), reconnectDelay_);
    } else {
        spdlog::info("worker {}: no coordinator at {}; retrying in {:.2f} s", workerId_,
                     options_.connect, reconnectDelay_);
    }
    Disconnect();
}

void Worker::Connect() {
    dealer_ = std::make_unique<zmq::socket_t>(context_, zmq::socket_type::dealer);
    net::ConfigureSocket(*dealer_);
    try {
        if (options_.curve) {
            net::MakeCurveClient(*dealer_, options_.curve->own, options_.curve->coordinator);
        }
        dealer_->connect(options_.connect);
    } catch (const zmq::error_t& e) {
        spdlog::error("worker {}: cannot connect to {}: {}", workerId_, options_.connect, e.what());
        dealer_.reset();
        exitCode_ = kExitUsage;
        return;
    }
    welcomed_ = false;
    const auto now = net::Clock::now();
    // Until a Welcome, wait for the coordinator as long as a silent one would be tolerated.
    coordinator_.emplace(deadAfterSeconds_, now);
    heartbeat_.emplace(heartbeatSeconds_, now);
    SendHello();
}

void Worker::SendHello() {
    proto::Envelope hello;
    proto::Hello* h = hello.mutable_hello();
    h->set_protocol_version(options_.protocolVersion);
    h->set_build_id(farm::BuildId());
    h->set_host(farm::HostName());
    h->set_pid(int32_t(getpid()));
    h->set_threads(options_.threads);
    h->set_math_variant(options_.mathVariant.empty() ? farm::MathVariant() : options_.mathVariant);
    SendToCoordinator(hello);
    spdlog::debug("worker {}: hello sent to {}", workerId_, options_.connect);
}

// Every disconnect drops the queued jobs: the coordinator requeues a lost worker's tiles.
void Worker::Disconnect() {
    queue_.StartGeneration();
    fetches_.Clear();
    dealer_.reset();
    welcomed_ = false;
    workerId_ = kNotJoined;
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

void Worker::ForwardResults() {
    uint64_t generation = 0;
    zmq::message_t envelope;
    while (results_.TryReceive(&generation, &envelope)) {
        // A result of a job from an earlier connection would hand the coordinator a credit it
        // never gave, and its tile has been requeued anyway.
        if (generation != queue_.generation() || !dealer_ || !welcomed_) continue;
        try {
            const size_t size = envelope.size();
            if (dealer_->send(envelope, zmq::send_flags::dontwait)) {
                counters_.sent += size;
                ++counters_.messagesSent;
                heartbeat_->Sent(net::Clock::now());
            }
        } catch (const zmq::error_t& e) {
            spdlog::warn("worker {}: cannot send a result: {}", workerId_, e.what());
        }
    }
}

void Worker::Handle(const net::Incoming& incoming) {
    const proto::Envelope& e = incoming.envelope;
    switch (e.body_case()) {
        case proto::Envelope::kWelcome:
            HandleWelcome(e.welcome());
            break;
        case proto::Envelope::kRefused:
            HandleRefused(e.refused());
            break;
        case proto::Envelope::kHeartbeat:
            break;
        case proto::Envelope::kTileJob:
            if (!welcomed_) {
                spdlog::warn("worker {}: tile job before a welcome; ignored", workerId_);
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
            HandleRelease(e.release());
            break;
        case proto::Envelope::kProtocolError:
            HandleProtocolError(e.protocol_error());
            break;
        default:
            spdlog::warn("worker {}: unexpected {} from the coordinator; ignored", workerId_,
                         net::BodyName(e));
            break;
    }
}

// The most jobs per render thread a worker asks for, whatever a coordinator says: a rogue
// coordinator's credits_per_thread must neither overflow threads x credits nor make the worker
// queue without bound. An honest coordinator asks for 2.
constexpr int kMaxCreditsPerThread = 16;

void Worker::HandleWelcome(const proto::Welcome& welcome) {
    welcomed_ = true;
    joinedOnce_ = true;
    // The coordinator's words are a peer's text: escaped and cut before any log line holds them.
    workerId_ = farm::PeerText(welcome.worker_id(), 64);
    if (welcome.heartbeat_seconds() > 0) heartbeatSeconds_ = welcome.heartbeat_seconds();
    if (welcome.dead_after_seconds() > 0) deadAfterSeconds_ = welcome.dead_after_seconds();
    if (welcome.credits_per_thread() > 0) {
        creditsPerThread_ = std::min(welcome.credits_per_thread(), kMaxCreditsPerThread);
    }
    heartbeat_->SetInterval(heartbeatSeconds_);
    coordinator_->SetDeadAfter(deadAfterSeconds_);
    backoff_.Reset();
    if (welcome.build_id() != farm::BuildId()) {
        spdlog::warn(
            "worker {}: coordinator build {} differs from this build {}; "
            "images may not be bit-identical",
            workerId_, farm::PeerText(welcome.build_id()), farm::BuildId());
    }
    spdlog::info("worker {}: joined the coordinator at {} ({} threads, at most {} a tile)",
                 workerId_, options_.connect, options_.threads, ByteSize(limits_.maxTileBytes));
    proto::Envelope credit;
    credit.mutable_credit()->set_count(options_.threads * creditsPerThread_);
    SendToCoordinator(credit);
}

void Worker::HandleRefused(const proto::Refused& refused) {
    spdlog::error("worker {}: the coordinator at {} refused this worker: {}", workerId_,
                  options_.connect, refused.reason());
    Disconnect();
    exitCode_ = kExitRefused;
}

void Worker::HandleRelease(const proto::Release& release) {
    const unsigned renderId = release.render_id() & 0xffffffffu;
    if (options_.once) {
        spdlog::info("worker {}: render {:08x} over; exiting (--once)", workerId_, renderId);
        Disconnect();
        exitCode_ = kExitOk;
        return;
    }
    spdlog::info("worker {}: render {:08x} over; waiting for the next one", workerId_, renderId);
    Disconnect();
    backoff_.Reset();
    // The coordinator that released us is closing down: give it time to go.
    reconnectDelay_ = 1.0;
    reconnectNow_ = true;
}

void Worker::HandleProtocolError(const proto::ProtocolError& error) {
    spdlog::warn("worker {}: coordinator says: {}", workerId_, error.message());
    if (error.reconnect()) {
        Disconnect();
        reconnectDelay_ = 0;
        reconnectNow_ = true;
    }
}

void Worker::HandleJob(const proto::TileJob& message) {
    const farm::TileKey key = farm::FromProto(message.key());
    Expected<render::RenderSettings> settings = farm::FromProto(message.settings());
    if (!settings.ok()) {
        spdlog::warn("worker {}: {}: {}", workerId_, farm::Describe(key),
                     settings.status().message());
        SendToCoordinator(
            farm::TileFailedMessage(key, settings.status().message(), farm::TileFailure::kTile));
        return;
    }
    // Before the bundle is fetched: a job this worker cannot afford costs it nothing.
    if (const Status fits = CheckJob(limits_, *settings); !fits.ok()) {
        spdlog::warn("worker {}: {}: refused: {}", workerId_, farm::Describe(key), fits.message());
        SendToCoordinator(farm::TileFailedMessage(
            key, "worker " + workerId_ + " refused the job: " + fits.message(),
            farm::TileFailure::kTile));
        return;
    }
    std::shared_ptr<CachedBundle> bundle = cache_.Find(message.bundle_hash());
    if (!bundle) {
        if (fetches_.Park(message)) {
            spdlog::info("worker {}: {}: fetching scene bundle {}", workerId_, farm::Describe(key),
                         message.bundle_hash());
            proto::Envelope request;
            request.mutable_bundle_request()->set_hash(message.bundle_hash());
            SendToCoordinator(request);
        }
        return;
    }
    Job job;
    job.key = key;
    job.settings = *settings;
    job.bundle = std::move(bundle);
    job.workerId = workerId_;
    queue_.Push(std::move(job));
}

void Worker::HandleBundle(const proto::Bundle& message) {
    std::optional<std::vector<proto::TileJob>> jobs = fetches_.TakeArrived(message.hash());
    if (!jobs) {
        spdlog::warn("worker {}: scene bundle {} that nobody asked for; ignored", workerId_,
                     message.hash());
        return;
    }
    Expected<farm::SceneBundle> bundle = farm::FromProto(message);
    if (!bundle.ok()) {
        spdlog::error("worker {}: scene bundle {}: {}", workerId_, message.hash(),
                      bundle.status().message());
        for (const proto::TileJob& job : *jobs) {
            SendToCoordinator(farm::TileFailedMessage(
                farm::FromProto(job.key()), bundle.status().message(), farm::TileFailure::kBundle));
        }
        return;
    }
    auto cached = std::make_shared<CachedBundle>(message.hash(), std::move(*bundle));
    spdlog::info("worker {}: scene bundle {} received ({} files)", workerId_, cached->hash(),
                 cached->bundle().files.size());
    cache_.Insert(cached);
    for (const proto::TileJob& job : *jobs) HandleJob(job);
}

void Worker::HandleCancel(const proto::CancelTile& cancel) {
    const farm::TileKey key = farm::FromProto(cancel.key());
    if (fetches_.Cancel(key) || queue_.Cancel(key)) {
        spdlog::info("worker {}: {} cancelled before it started", workerId_, farm::Describe(key));
        SendToCoordinator(farm::TileFailedMessage(key, "cancelled", farm::TileFailure::kCancelled));
    } else {
        spdlog::info("worker {}: {} cancelled while rendering (or already sent)", workerId_,
                     farm::Describe(key));
    }
}

void Worker::StartThreads() {
    const RenderHooks hooks{options_.tileDelayMs, options_.failEveryTile};
    for (int i = 0; i < std::max(1, options_.threads); ++i) {
        // The thread creates its own end of the result channel: a ZeroMQ socket stays on the
        // thread that made it.
        threads_.emplace_back(
            [this, hooks, i] { RenderThread(queue_, context_, results_, hooks, i).Run(); });
    }
}

void Worker::StopThreads() {
    queue_.Stop();
    for (std::thread& t : threads_) t.join();
    threads_.clear();
}

}  // namespace

int RunWorker(const WorkerOptions& options) {
    Worker worker(options);
    return worker.Run();
}

void RequestStop() { gStopRequested.store(true); }

}  // namespace rayfarm::worker
