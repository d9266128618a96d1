#pragma once

#include <atomic>
#include <chrono>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "common/farm/bundle.h"
#include "common/farm/result_check.h"
#include "common/farm/tile_key.h"
#include "common/net/connection_gate.h"
#include "common/net/framing.h"
#include "common/net/heartbeat.h"
#include "common/net/zap_authenticator.h"
#include "common/render/assembler.h"
#include "common/render/filter.h"
#include "common/util/line_budget.h"
#include "common/util/stopwatch.h"
#include "coordinator/farm.h"
#include "coordinator/farm_processes.h"
#include "coordinator/farm_progress.h"
#include "coordinator/farm_service.h"
#include "coordinator/file_budget.h"
#include "coordinator/job_board.h"
#include "coordinator/journal.h"
#include "coordinator/parsed_bundles.h"
#include "coordinator/render_job.h"
#include "coordinator/tile_book.h"
#include "coordinator/worker_costs.h"
#include "service/farm_status.h"
#include "service/job_store.h"

// The broker behind RenderOnFarm and ServeFarm, shared by farm.cpp (start, loop, timers,
// output), farm_messages.cpp (answering each message), farm_verify.cpp and farm_service.cpp
// (the service's jobs from its store); nothing else includes it. It owns the socket, decodes,
// keeps the workers' connections (liveness, heartbeats, stats) and asks the JobBoard what to
// deal, requeue, fence, back up, expire or block. Each render on the board is a RenderJob:
// `rayfarm render` runs one to its end, `rayfarm serve` runs its store's jobs until stopped.

namespace rayfarm::coordinator {

// Workers that must say they cannot load the scene before the render fails on their word:
// two independent ones, since any one peer may lie. (Or fewer, when no other can come.)
inline constexpr int kBundleErrorAgreement = 2;

// Connections that have not said hello: closed after this long (a worker's hello comes within
// a round trip of its connection, so this is ample on any network), and never more than this
// many at once that have had a second's chance (the longest waiting go), nor more than the hard
// bound at all. Bounded, a flood of silent or unauthenticated connections cannot fill the file
// table and lock real workers out; the second's chance keeps a burst of real workers (a farm
// coming back to a restarted coordinator) from losing its hellos. A low file limit lowers both
// bounds (file_budget.h).
inline constexpr double kHelloWithinSeconds = 5;
inline constexpr size_t kMaxConnectionsWithoutHello = 64;
inline constexpr double kHelloChanceSeconds = 1;
inline constexpr size_t kHardMaxConnectionsWithoutHello = 256;
// Log lines caused by peers' bad messages (malformed, from unknown peers), a second; the rest
// are counted and named by the next one.
inline constexpr int kPeerTroubleLinesPerSecond = 10;
// Released local workers exit on their own (--once) within a round trip; this is their grace
// before SIGTERM, then SIGKILL.
inline constexpr double kLocalWorkerGraceSeconds = 2.0;
// A service restarts a local worker that died after a pause: the first, doubled each time
// one dies within kLocalWorkerYoungSeconds of the last restart, up to the cap.
inline constexpr double kLocalRestartFirstSeconds = 0.5;
inline constexpr double kLocalRestartMaxSeconds = 60.0;
inline constexpr double kLocalWorkerYoungSeconds = 30.0;
// Refusals (another protocol version) kept for the error when no worker could join.
inline constexpr size_t kRefusalsKept = 8;
// Warnings (a worker of another build...) kept for the output, and workers kept after they
// went (for a service's status; a one-shot render keeps all, for its summary).
inline constexpr size_t kWarningsKept = 16;
inline constexpr size_t kRetiredKept = 64;

// One connected worker, as the broker sees it: its connection and its statistics. Its
// credit, tiles and failures are in the TileBook, under the same peer.
struct WorkerConnection {
    std::string peer;  // ROUTER routing id
    // Under CURVE: the NAME and public key (Z85) its connection was admitted with, checked
    // against the allow-list again every few seconds. Empty without CURVE.
    std::string keyName;
    std::string key;
    WorkerStats stats;
    net::Liveness liveness;
    net::HeartbeatTimer heartbeat;
    util::Stopwatch joined;
    WorkerCosts costs{};  // from the arrival times of its results
    int fd = -1;  // its connection's descriptor (ZMQ_SRCFD), for the gate to close; -1 unknown
};

// What `rayfarm serve` gives the broker: the durable jobs, the live status it publishes, and
// the flags the HTTP API and the caller raise.
struct ServiceLink {
    service::JobStore* store = nullptr;
    service::FarmStatusBoard* status = nullptr;
    // Raised when the store changed: wakes the loop's poll, which reads the store at once.
    const util::Wakeup* jobsChanged = nullptr;
    const std::atomic<bool>* stop = nullptr;  // return from Serve() when set
    ServeOptions rules;
};

class Coordinator {
public:
    // One render, to its end. Errors of Run() are RenderOnFarm's (farm.h).
    Coordinator(const farm::SceneBundle& bundle, const render::RenderSettings& settings,
                const FarmOptions& options);
    Expected<FarmOutput> Run();

    // The service: the store's jobs, until stopped. Errors of Serve() are ServeFarm's.
    Coordinator(const FarmOptions& options, ServiceLink link);
    Status Serve();

private:
    Status Start();
    // Keys or --insecure, the authenticator, CURVE on the socket (farm_curve.cpp); before any
    // bind.
    Status StartCurve();
    // Every allowListCheckSeconds, and at once after a SIGHUP: revokes each connected worker
    // whose key the allow-list no longer admits (farm_revocation.cpp).
    void CheckRevocations(net::Clock::time_point now);
    Status BindAndStartLocalWorkers();
    // The service's: starts local workers again, up to options_.localWorkers, once the pause
    // after the last death is over.
    void RestartLocalWorkers(net::Clock::time_point now);
    // Creates the journal, or with --resume replays it into the image and the book.
    Status OpenJournal(RenderJob& job);
    void Journal(RenderJob& job, const std::string& record);
    // The job a key names; null for one the broker does not run (a fenced answer).
    RenderJob* FindJob(uint64_t renderId);
    // The job whose bundle has this hash; null for none.
    RenderJob* JobWithBundle(const std::string& hash);
    // Starts one job on the board.
    RenderJob& AddJob(std::shared_ptr<const farm::SceneBundle> bundle,
                      const render::RenderSettings& settings, uint64_t renderId, int priority);
    // The service's side (farm_service.cpp): the store's jobs onto the board and back.
    Status ServeLoop();
    Status Reconcile(bool force = false);
    // How long the loop may sleep in its poll, at most `longest`: less while a change the
    // store was woken for waits for the reads' spacing.
    std::chrono::milliseconds ServicePoll(std::chrono::milliseconds longest) const;
    Status LoadJob(const service::JobSummary& summary);
    Status RestoreTiles(RenderJob& job);
    Status FinishJobs();
    void DropJob(uint64_t renderId);
    // A few times a second, or now when `force`.
    void PublishStatus(bool force = false);
    void EmitEvent(const std::string& kind, std::optional<service::JobId> job,
                   const std::string& worker, const std::string& detail);
    Status Stopped(int signal);
    Status Loop();
    // Answering messages (farm_messages.cpp).
    void HandleMessage(const net::Incoming& incoming);
    // Whether a line about a peer's bad message may be logged now (kPeerTroubleLinesPerSecond;
    // the first one after a pause says how many were held back).
    bool PeerTroubleLineAllowed();
    void ReportGate() const;
    void HandleBody(WorkerConnection& worker, const proto::Envelope& e);
    void HandleHello(const net::Incoming& incoming);
    void HandleCredit(WorkerConnection& worker, int count);
    void HandleBundleRequest(WorkerConnection& worker, const std::string& hash);
    Status HandleResult(WorkerConnection& worker, const proto::TileResult& result);
    Status HandleFailure(WorkerConnection& worker, const proto::TileFailed& failed);
    // A worker says it cannot load the scene bundle (`message` already made safe to log).
    Status BundleError(WorkerConnection& worker, RenderJob& job, const std::string& message);
    // The loop's timers and the book's orders (farm.cpp).
    void Dispatch();
    void SendOrders();
    // A worker is gone: its tiles back to the queue, its statistics kept; Retire also closes
    // its connection, Forget leaves it open (the peer is starting over on it).
    void Retire(WorkerConnection& worker, const std::string& state);
    void Forget(WorkerConnection& worker, const std::string& state);
    // Its rates and costs as of now, into its statistics (at the end, or when it goes).
    void CloseStats(WorkerConnection& worker);
    // One of the local workers this coordinator started, saying hello for the first time:
    // those always join, so that no flood can lock them out (farm_messages.cpp).
    bool IsOwnLocalWorker(const proto::Hello& hello) const;
    // A hello from beyond the file budget's workers is refused (true), its connection left to
    // the gate to close.
    bool RefusedAsFull(const net::Incoming& incoming);
    void CheckLiveness(net::Clock::time_point now);
    void CheckLocalProcesses();
    Status CheckTimeout(net::Clock::time_point now);
    std::string NoWorkerMessage() const;
    // Verification (farm_verify.cpp): what the book's verdict on an accepted result means for
    // the image, the coordinator's own renders, and a liar's tiles taken back out.
    void TakeResult(RenderJob& job, Verdict verdict, const farm::TileKey& key,
                    render::TileResult result, const proto::TileResult& message,
                    const std::string& worker);
    void IntoImage(RenderJob& job, const render::TileResult& result,
                   const proto::TileResult& message, const std::string& worker);
    Status CollectOwnResults();
    Status CollectOwnResults(RenderJob& job);
    void Discard(const Order& order);
    // The service's store: an accepted tile kept (before it counts), or taken back out.
    void Record(RenderJob& job, int tileIndex, const proto::TileResult& message,
                const std::string& worker);
    void Unrecord(RenderJob& job, int tileIndex);
    void LogVerification(const RenderJob& job) const;
    // The local workers ReleaseAll() told that the render is over: the ones that joined.
    std::vector<pid_t> ReleasedLocalWorkers() const;
    void ReleaseAll();
    void Report(bool final);
    FarmProgress Progress() const;
    FarmOutput Output();
    bool SendTo(const std::string& peer, const proto::Envelope& envelope);
    WorkerConnection* Find(const std::string& peer);
    // What log lines start with after "farm: render ": the one render's id, or "service".
    std::string Short() const { return only_ ? only_->Short() : std::string("service"); }

    const FarmOptions& options_;
    std::optional<ServiceLink> service_;  // `rayfarm serve`; none for one render
    util::Stopwatch clock_;
    JobBoard board_;
    std::map<uint64_t, std::unique_ptr<RenderJob>> jobs_;  // by render id
    RenderJob* only_ = nullptr;  // `rayfarm render`: its one job, in jobs_ for good

    zmq::context_t context_;
    // Before router_, so it is bound before the CURVE socket binds and outlives it: without a
    // bound handler libzmq admits every CURVE client. Null without --key.
    std::unique_ptr<net::ZapAuthenticator> authenticator_;
    zmq::socket_t router_;
    std::optional<net::ConnectionGate> gate_;  // watches router_; set by Start(), before any bind
    FileBudget fileBudget_;                    // set by Start(), from the raised file limit
    uint64_t refusedFull_ = 0;                 // hellos refused because the farm was full
    uint64_t closedConnectionMessages_ = 0;    // read from connections the gate closed: ignored
    util::LineBudget peerTroubleLines_{kPeerTroubleLinesPerSecond};
    net::WireCounters counters_;
    PrivateDir privateDir_;
    LocalWorkers local_;
    std::vector<std::string> localWorkerCurveArgs_;  // --key, --coordinator-key: throw-away
    std::string localWorkerBinary_;
    std::vector<std::string> localWorkerArgs_;  // everything after the binary
    net::Clock::time_point nextLocalRestart_{};
    double localRestartPause_ = kLocalRestartFirstSeconds;
    util::Stopwatch sinceLocalRestart_;
    net::Clock::time_point nextAllowListCheck_{};
    // Connections (routing ids) whose key was revoked: whatever they send is dropped. A
    // revoked key cannot connect again, so this grows only with revocations, and is capped.
    std::set<std::string> revokedPeers_;
    std::vector<std::string> revoked_;  // worker ids, for the error when no worker is left
    std::vector<std::string> localExits_;

    std::map<std::string, WorkerConnection> workers_;  // by routing id
    std::vector<WorkerStats> retired_;
    std::vector<std::string> joinOrder_;  // worker ids, for the output
    int nextWorkerNumber_ = 1;
    std::vector<std::string> refusals_;
    std::vector<std::string> warnings_;
    net::Clock::time_point lastUsable_;
    int bundlesSent_ = 0;
    std::optional<Status> fatal_;

    // The service's: when the store was last read, tiles accepted since the start, and the
    // jobs that could not be loaded (so they are not tried again every turn).
    util::Stopwatch sinceReconcile_;
    bool storeChanged_ = false;  // woken for a change not read yet
    util::Stopwatch sinceStatus_;
    int64_t tilesAccepted_ = 0;
    std::map<service::JobId, uint64_t> renderIdOfJob_;  // the store's jobs on the board
    std::map<uint64_t, std::string> failedReasons_;     // jobs that failed, by render id
    std::set<service::JobId> unloadable_;  // failed to load; failed in the store, not retried
    ParsedBundles parsedBundles_;          // the scenes of the jobs loaded, by their manifests

    ProgressPrinter progress_;
    util::Stopwatch sinceProgress_;
    util::Stopwatch sincePreview_;
};

}  // namespace rayfarm::coordinator
