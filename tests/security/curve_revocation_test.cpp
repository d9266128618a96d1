// Revoking a worker that is connected: its NAME.pub removed from the allow-list mid-render,
// then SIGHUP (or nothing: the periodic re-read). From then on it gets no job, what it sends
// is dropped, its tiles go back to the queue, the log says "revoked worker NAME/wN", and the
// render finishes with the single-process bytes. The revoked peer is an honest one that
// renders real tiles in this process, so only the revocation can stop its work. Every test
// binds 127.0.0.1 on an ephemeral port and stops every process and thread it starts.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "common/farm/convert.h"
#include "common/net/curve_key_files.h"
#include "common/net/curve_sockets.h"
#include "common/net/framing.h"
#include "common/render/tile_renderer.h"
#include "common/util/log.h"
#include "coordinator/farm.h"
#include "tests/farm_test_util.h"
#include "tests/security/captured_log.h"
#include "tests/security/forger.h"

namespace rayfarm::farmtest {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using coordinator::FarmOptions;
using coordinator::FarmOutput;

// A worker in this process that does honest work over CURVE: it renders every job it gets
// with the test's World (slowly, so that the render lasts past the revocation) and gives
// its credit back with each result. It notes when each job arrived.
class HonestPeer {
public:
    HonestPeer(const std::string& endpoint, const net::CurveKeyPair& keys,
               const net::CurveKey& coordinatorKey, const render::World& world)
        : world_(world), socket_(context_, zmq::socket_type::dealer) {
        net::ConfigureSocket(socket_);
        net::MakeCurveClient(socket_, keys, coordinatorKey);
        socket_.connect(endpoint);
        thread_ = std::thread([this] { Run(); });
    }
    ~HonestPeer() {
        stop_ = true;
        thread_.join();
    }
    // Jobs that arrived after `moment`.
    int JobsAfter(Clock::time_point moment) const {
        const std::lock_guard<std::mutex> lock(mutex_);
        int count = 0;
        for (Clock::time_point arrival : arrivals_) count += arrival > moment ? 1 : 0;
        return count;
    }
    int jobs() const { return JobsAfter(Clock::time_point::min()); }

private:
    void Run() {
        net::Send(socket_, PeerHello("honest-peer", 1), nullptr);
        std::optional<render::TileRenderer> renderer;
        while (!stop_) {
            zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
            zmq::poll(&item, 1, std::chrono::milliseconds(50));
            net::Incoming in;
            while (!stop_ && net::Receive(socket_, &in, nullptr)) {
                if (!in.status.ok()) continue;
                if (in.envelope.has_welcome()) {
                    proto::Envelope credit;
                    credit.mutable_credit()->set_count(2);
                    net::Send(socket_, credit, nullptr);
                } else if (in.envelope.has_tile_job()) {
                    {
                        const std::lock_guard<std::mutex> lock(mutex_);
                        arrivals_.push_back(Clock::now());
                    }
                    const proto::TileJob& job = in.envelope.tile_job();
                    if (!renderer) renderer.emplace(world_, *farm::FromProto(job.settings()));
                    std::this_thread::sleep_for(std::chrono::milliseconds(20));
                    const farm::TileKey key = farm::FromProto(job.key());
                    proto::Envelope result;
                    farm::ToProto(renderer->Render(key.tileIndex), key,
                                  result.mutable_tile_result());
                    net::Send(socket_, result, nullptr);
                }
            }
            proto::Envelope beat;
            beat.mutable_heartbeat();
            net::Send(socket_, beat, nullptr);
        }
    }

    const render::World& world_;
    zmq::context_t context_;
    zmq::socket_t socket_;
    std::atomic<bool> stop_{false};
    mutable std::mutex mutex_;
    std::vector<Clock::time_point> arrivals_;
    std::thread thread_;
};

class CurveRevocationTest : public ::testing::Test {
protected:
    void SetUp() override {
        keys_.MakeWorkerKey("bob", true);
        keys_.MakeWorkerKey("carol", true);
    }

    // bob, a real worker, and carol, the honest peer, on a CURVE farm; carol's key is removed
    // from the allow-list once she has delivered a tile, and `afterRemoval` runs then.
    struct Revocation {
        Expected<FarmOutput> out = Status::Error("not run");
        Clock::time_point removedAt{};
        std::optional<Clock::time_point> goneAt;  // when the progress first lacked carol
        int carolJobs = 0;
        int carolJobsLate = 0;  // arrived over half a second after she was gone
        std::string log;
    };
    Revocation RenderAndRevokeCarol(double allowListCheckSeconds,
                                    const std::function<void()>& afterRemoval) {
        FarmOptions options = TestOptions();
        options.listen = "tcp://127.0.0.1:*";
        options.keyFile = keys_.Path("coordinator.key");
        options.authorizedWorkersDir = keys_.AllowList();
        options.allowListCheckSeconds = allowListCheckSeconds;
        options.waitForWorkers = 2;
        Expected<net::CurveKeyPair> carolKeys = net::ReadSecretKeyFile(keys_.Path("carol.key"));
        EXPECT_TRUE(carolKeys.ok());
        std::unique_ptr<HonestPeer> carol;
        std::vector<std::unique_ptr<ChildProcess>> workers;
        Revocation r;
        options.onListening = [&](const std::string& endpoint) {
            workers.push_back(StartWorker(
                endpoint, {"--key", keys_.Path("bob.key"), "--coordinator-key",
                           keys_.Path("coordinator.pub"), "--once", "--test-tile-delay-ms=10"}));
            carol = std::make_unique<HonestPeer>(endpoint, *carolKeys, keys_.coordinatorKey(),
                                                 TestWorld());
        };
        bool removed = false;
        options.onProgress = [&](const coordinator::FarmProgress& p) {
            bool carolConnected = false;
            int carolTiles = 0;
            for (const coordinator::WorkerStats& w : p.workers) {
                if (w.id.rfind("carol/", 0) != 0) continue;
                carolConnected = true;
                carolTiles = w.tiles;
            }
            if (!removed && carolTiles >= 1) {
                removed = true;
                fs::remove(keys_.AllowList() + "/carol.pub");
                r.removedAt = Clock::now();
                afterRemoval();
            } else if (removed && !carolConnected && !r.goneAt) {
                r.goneAt = Clock::now();
            }
        };
        CapturedLog log;
        r.out = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
        r.log = log.text();
        if (carol) {
            r.carolJobs = carol->jobs();
            if (r.goneAt) {
                r.carolJobsLate = carol->JobsAfter(*r.goneAt + std::chrono::milliseconds(500));
            }
        }
        return r;
    }

    static void ExpectCarolRevokedAndTheImageUnchanged(const Revocation& r) {
        ASSERT_TRUE(r.out.ok()) << r.out.status().message();
        EXPECT_TRUE(SameBytes(r.out->image, LocalImage()));
        ASSERT_TRUE(r.goneAt.has_value()) << "carol was never revoked";
        EXPECT_GE(r.carolJobs, 1);
        EXPECT_EQ(r.carolJobsLate, 0) << "the revoked peer still got jobs";
        bool carolSeen = false;
        for (const coordinator::WorkerStats& w : r.out->workers) {
            if (w.id.rfind("carol/", 0) == 0) {
                carolSeen = true;
                EXPECT_EQ(w.state, "revoked");
            } else {
                EXPECT_EQ(w.id.rfind("bob/", 0), 0u) << w.id;
                EXPECT_EQ(w.state, "finished");
            }
        }
        EXPECT_TRUE(carolSeen);
        EXPECT_NE(r.log.find("revoked worker carol/w"), std::string::npos) << r.log;
    }

    KeyFolder keys_;
};

TEST_F(CurveRevocationTest, SighupRevokesAConnectedWorkerAndTheRenderFinishesWithoutIt) {
    // No periodic re-read within the render: only the signal can revoke carol.
    const Revocation r = RenderAndRevokeCarol(3600, [] { std::raise(SIGHUP); });
    ExpectCarolRevokedAndTheImageUnchanged(r);
}

TEST_F(CurveRevocationTest, ThePeriodicReadRevokesAConnectedWorkerWithinSeconds) {
    const Revocation r = RenderAndRevokeCarol(0.5, [] {});
    ExpectCarolRevokedAndTheImageUnchanged(r);
    ASSERT_TRUE(r.goneAt.has_value());
    EXPECT_LT(std::chrono::duration<double>(*r.goneAt - r.removedAt).count(), 5.0);
}

}  // namespace
}  // namespace rayfarm::farmtest
