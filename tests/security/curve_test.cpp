// CURVE on the farm, attacked: an allowed worker renders the single-process bytes over
// tcp://127.0.0.1; a worker with no key, with a wrong coordinator key, with a key not on the
// allow-list, or whose key was revoked mid-render gets no job, and a peer of each kind that
// asks for the scene gets not one message while an allowed worker renders; the log names
// the refused key; --listen tcp:// without --key is refused with directions. Every test
// binds 127.0.0.1 on ephemeral ports, bounds its waits with short worker timeouts, and kills
// every process it starts.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "common/farm/protocol.h"
#include "common/net/curve_key_files.h"
#include "common/net/curve_sockets.h"
#include "common/net/framing.h"
#include "coordinator/farm.h"
#include "tests/farm_test_util.h"
#include "tests/security/captured_log.h"
#include "worker/worker.h"

namespace rayfarm::farmtest {
namespace {

namespace fs = std::filesystem;
using coordinator::FarmOptions;
using coordinator::FarmOutput;
using farm::SceneBundle;

// A peer that is not admitted and asks, as a worker would, for work and for the scene (by
// its real hash: knowing it must not help), again and again over one connection; it counts
// every message it gets. CURVE with `keys` and `serverKey` when given, else plain.
class Probe {
public:
    Probe(const std::string& endpoint, const std::string& bundleHash,
          const std::optional<net::CurveKeyPair>& keys,
          const std::optional<net::CurveKey>& serverKey)
        : socket_(context_, zmq::socket_type::dealer) {
        net::ConfigureSocket(socket_);
        if (keys) net::MakeCurveClient(socket_, *keys, *serverKey);
        socket_.connect(endpoint);
        thread_ = std::thread([this, bundleHash] { Run(bundleHash); });
    }
    ~Probe() {
        stop_ = true;
        thread_.join();
    }
    int received() const { return received_; }

private:
    void Run(const std::string& bundleHash) {
        proto::Envelope hello;
        hello.mutable_hello()->set_protocol_version(farm::kProtocolVersion);
        hello.mutable_hello()->set_build_id(farm::BuildId());
        hello.mutable_hello()->set_math_variant(farm::MathVariant());
        hello.mutable_hello()->set_host("probe");
        hello.mutable_hello()->set_pid(1);
        hello.mutable_hello()->set_threads(1);
        proto::Envelope credit;
        credit.mutable_credit()->set_count(4);
        proto::Envelope bundleRequest;
        bundleRequest.mutable_bundle_request()->set_hash(bundleHash);
        while (!stop_) {
            for (const proto::Envelope* e : {&hello, &credit, &bundleRequest}) {
                (void)net::Send(socket_, *e, nullptr);
            }
            zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
            zmq::poll(&item, 1, std::chrono::milliseconds(100));
            zmq::message_t message;
            while (socket_.recv(message, zmq::recv_flags::dontwait)) ++received_;
        }
    }

    zmq::context_t context_;
    zmq::socket_t socket_;
    std::atomic<bool> stop_{false};
    std::atomic<int> received_{0};
    std::thread thread_;
};

class SecurityCurveTest : public ::testing::Test {
protected:
    std::vector<std::string> WorkerKeyFlags(const std::string& name,
                                            const std::string& coordinator = "coordinator") {
        return {"--key", keys_.Path(name + ".key"), "--coordinator-key",
                keys_.Path(coordinator + ".pub")};
    }

    // A coordinator with CURVE on 127.0.0.1 that starts one remote-style worker with `flags`
    // once it listens. A worker that never joins fails the render after `timeoutSeconds`.
    Expected<FarmOutput> RenderWith(std::vector<std::string> flags, double timeoutSeconds = 10) {
        return RenderWith(std::move(flags), timeoutSeconds, CurveOptions());
    }
    Expected<FarmOutput> RenderWith(std::vector<std::string> flags, double timeoutSeconds,
                                    FarmOptions options) {
        options.workerTimeoutSeconds = timeoutSeconds;
        flags.push_back("--once");
        options.onListening = [&](const std::string& endpoint) {
            workers_.push_back(StartWorker(endpoint, flags, "info", keys_.Path("worker.log")));
        };
        return coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    }
    FarmOptions CurveOptions() const {
        FarmOptions options = TestOptions();
        options.listen = "tcp://127.0.0.1:*";
        options.keyFile = keys_.Path("coordinator.key");
        options.authorizedWorkersDir = keys_.AllowList();
        return options;
    }

    KeyFolder keys_;
    std::vector<std::unique_ptr<ChildProcess>> workers_;  // killed at the end of each test
};

// A render that never got a tile from its only worker: failed for want of a worker, 0 done.
void ExpectNoJobDone(const Expected<FarmOutput>& out) {
    ASSERT_FALSE(out.ok()) << "the render completed with an unauthorised worker";
    EXPECT_NE(out.status().message().find("no rayfarm-worker joined"), std::string::npos)
        << out.status().message();
    EXPECT_NE(out.status().message().find("; 0 of "), std::string::npos) << out.status().message();
}

TEST_F(SecurityCurveTest, AllowedWorkerRendersTheSingleProcessBytesKnownByItsKey) {
    keys_.MakeWorkerKey("alice", true);
    Expected<FarmOutput> out = RenderWith(WorkerKeyFlags("alice"));
    ASSERT_TRUE(out.ok()) << out.status().message();
    EXPECT_TRUE(SameBytes(out->image, LocalImage()));
    ASSERT_EQ(out->workers.size(), 1u);
    EXPECT_EQ(out->workers[0].id, "alice/w1");
}

TEST_F(SecurityCurveTest, LocalWorkersNeedNoUserKeyBesideCurveRemoteOnes) {
    keys_.MakeWorkerKey("alice", true);
    FarmOptions options = CurveOptions();
    options.localWorkers = 1;
    options.waitForWorkers = 2;
    Expected<FarmOutput> out = RenderWith(WorkerKeyFlags("alice"), 10, options);
    ASSERT_TRUE(out.ok()) << out.status().message();
    EXPECT_TRUE(SameBytes(out->image, LocalImage()));
    std::vector<std::string> names;
    for (const coordinator::WorkerStats& w : out->workers) names.push_back(w.id.substr(0, 6));
    EXPECT_NE(std::find(names.begin(), names.end(), "local/"), names.end());
    EXPECT_NE(std::find(names.begin(), names.end(), "alice/"), names.end());
    // The throw-away key went no further than the coordinator's private folder.
    EXPECT_EQ(std::distance(fs::directory_iterator(keys_.AllowList()), fs::directory_iterator()),
              1);
}

TEST_F(SecurityCurveTest, WorkerWithoutKeyGetsNoJob) {
    ExpectNoJobDone(RenderWith({"--insecure"}, 2));
}

TEST_F(SecurityCurveTest, WorkerWithWrongCoordinatorKeyGetsNoJob) {
    keys_.MakeWorkerKey("alice", true);
    keys_.MakeWorkerKey("impostor", false);  // alice is told the impostor is her coordinator
    ExpectNoJobDone(RenderWith(WorkerKeyFlags("alice", "impostor"), 2));
}

TEST_F(SecurityCurveTest, WorkerNotOnTheAllowListGetsNoJobAndIsNamedRefused) {
    keys_.MakeWorkerKey("mallory", false);
    Expected<FarmOutput> out = RenderWith(WorkerKeyFlags("mallory"), 2);
    ExpectNoJobDone(out);
    EXPECT_NE(out.status().message().find("refused by the CURVE authenticator"), std::string::npos)
        << out.status().message();
}

TEST_F(SecurityCurveTest, RevokedKeyIsRefusedOnItsNextConnection) {
    keys_.MakeWorkerKey("alice", true);
    FarmOptions options = CurveOptions();
    std::vector<std::string> flags = WorkerKeyFlags("alice");
    flags.push_back("--test-tile-delay-ms=30");  // 108 tiles: seconds, time to revoke mid-way
    bool revoked = false;
    std::string endpoint;
    options.onProgress = [&](const coordinator::FarmProgress& p) {
        if (revoked || p.tilesDone < 1 || workers_.empty()) return;
        revoked = true;
        fs::remove(keys_.AllowList() + "/alice.pub");
        workers_[0]->Signal(SIGKILL);
        workers_[0]->Wait(5);
        workers_.push_back(StartWorker(endpoint, flags, "info"));
    };
    options.onListening = [&](const std::string& listening) {
        endpoint = listening;
        workers_.push_back(StartWorker(endpoint, flags, "info"));
    };
    options.workerTimeoutSeconds = 2;
    Expected<FarmOutput> out = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_TRUE(revoked);
    ASSERT_FALSE(out.ok()) << "the revoked worker finished the render";
    EXPECT_NE(out.status().message().find("refused by the CURVE authenticator"), std::string::npos)
        << out.status().message();
}

TEST_F(SecurityCurveTest, PeersWithoutTheRightKeysGetNoMessageWhileAnAllowedWorkerRenders) {
    keys_.MakeWorkerKey("alice", true);
    keys_.MakeWorkerKey("bob", true);  // allowed, but told the impostor is the coordinator
    keys_.MakeWorkerKey("impostor", false);
    keys_.MakeWorkerKey("stranger", false);
    const net::CurveKeyPair bob = *net::ReadSecretKeyFile(keys_.Path("bob.key"));
    const net::CurveKeyPair stranger = *net::ReadSecretKeyFile(keys_.Path("stranger.key"));
    const net::CurveKey coordinator = *net::ReadPublicKeyFile(keys_.Path("coordinator.pub"));
    const net::CurveKey impostor = *net::ReadPublicKeyFile(keys_.Path("impostor.pub"));
    FarmOptions options = CurveOptions();
    std::vector<std::string> flags = WorkerKeyFlags("alice");
    flags.push_back("--once");
    flags.push_back("--test-tile-delay-ms=10");  // long enough for every probe to try again
    std::vector<std::unique_ptr<Probe>> probes;
    options.onListening = [&](const std::string& endpoint) {
        const std::string hash = farm::BundleHash(TestBundle());
        probes.push_back(std::make_unique<Probe>(endpoint, hash, std::nullopt, std::nullopt));
        probes.push_back(std::make_unique<Probe>(endpoint, hash, stranger, coordinator));
        probes.push_back(std::make_unique<Probe>(endpoint, hash, bob, impostor));
        workers_.push_back(StartWorker(endpoint, flags, "info"));
    };
    CapturedLog log;
    Expected<FarmOutput> out = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    const std::string logText = log.text();
    ASSERT_TRUE(out.ok()) << out.status().message();
    EXPECT_TRUE(SameBytes(out->image, LocalImage()));
    ASSERT_EQ(out->workers.size(), 1u);
    EXPECT_EQ(out->workers[0].id, "alice/w1");
    ASSERT_EQ(probes.size(), 3u);
    EXPECT_EQ(probes[0]->received(), 0) << "a plaintext peer heard the coordinator";
    EXPECT_EQ(probes[1]->received(), 0) << "a key not on the list heard the coordinator";
    EXPECT_EQ(probes[2]->received(), 0) << "a worker with the wrong coordinator key heard it";
    // The log says whom it refused: the address and the start of the key, never all of it.
    const std::string refusal =
        "refused a worker from 127.0.0.1: key " + stranger.publicKey.Abbreviated();
    EXPECT_NE(logText.find(refusal), std::string::npos) << logText;
    EXPECT_EQ(logText.find(stranger.publicKey.z85()), std::string::npos) << logText;
}

TEST_F(SecurityCurveTest, ListenOnTcpWithoutKeyFailsAndSaysHowToMakeKeys) {
    FarmOptions options = TestOptions();
    options.listen = "tcp://127.0.0.1:*";
    Expected<FarmOutput> out = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_FALSE(out.ok());
    EXPECT_NE(out.status().message().find("without --key"), std::string::npos);
    EXPECT_NE(out.status().message().find("rayfarm keygen -o coordinator"), std::string::npos)
        << out.status().message();
}

TEST_F(SecurityCurveTest, InsecureListenStillRendersTheSameBytes) {
    FarmOptions options = TestOptions();
    options.listen = "tcp://127.0.0.1:*";
    options.insecure = true;
    Expected<FarmOutput> out = RenderWith({"--insecure"}, 10, options);
    ASSERT_TRUE(out.ok()) << out.status().message();
    EXPECT_TRUE(SameBytes(out->image, LocalImage()));
    EXPECT_EQ(out->workers[0].id, "w1");
}

TEST_F(SecurityCurveTest, WorkerRefusesTcpWithoutKeysOrInsecure) {
    ChildProcess worker(WorkerBinary(), {"--connect", "tcp://127.0.0.1:1", "--once"},
                        keys_.Path("refused.log"));
    std::optional<int> status = worker.Wait(10);
    ASSERT_TRUE(status.has_value());
    EXPECT_EQ(WEXITSTATUS(*status), worker::kExitUsage);
    EXPECT_NE(ReadFile(keys_.Path("refused.log")).find("rayfarm keygen -o NAME"),
              std::string::npos);
}

}  // namespace
}  // namespace rayfarm::farmtest
