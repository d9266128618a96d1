// Fault injection: workers killed with -9, stopped with SIGTERM, joining late, speaking
// another protocol version, garbage on the wire, a bundle with a missing asset, no workers.
// Each test binds ipc:// endpoints in a private folder only and stops what it starts.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <memory>
#include <thread>
#include <zmq.hpp>

#include "common/farm/protocol.h"
#include "common/net/framing.h"
#include "common/util/stopwatch.h"
#include "coordinator/farm.h"
#include "tests/farm_test_util.h"

namespace rayfarm::farmtest {
namespace {

using coordinator::FarmOptions;
using coordinator::FarmOutput;
using coordinator::FarmProgress;
using coordinator::WorkerStats;
using farm::SceneBundle;

class FarmFaultsTest : public ::testing::Test {
protected:
    TempDir dir_;
};

// 108 tiles of 8 px at 30 ms each: a render of a second or two, long enough to hurt it.
constexpr const char* kSlow = "--test-tile-delay-ms=30";

TEST_F(FarmFaultsTest, KillMinus9MidRenderGivesSameBytes) {
    const std::string endpoint = dir_.Endpoint("farm.ipc");
    auto victim = StartWorker(endpoint, {kSlow});
    auto survivor = StartWorker(endpoint, {kSlow});
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    bool killed = false;
    options.onProgress = [&](const FarmProgress& p) {
        if (!killed && p.tilesDone >= 10) {
            victim->Signal(SIGKILL);
            killed = true;
        }
    };
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    ASSERT_TRUE(killed);
    EXPECT_TRUE(SameBytes(farm->image, LocalImage()));
    const WorkerStats* dead = FindWorker(*farm, victim->pid());
    ASSERT_NE(dead, nullptr);
    EXPECT_EQ(dead->state, "dead");
    EXPECT_GE(farm->tilesRequeued, 1);  // it held tiles in flight when it died
    const WorkerStats* alive = FindWorker(*farm, survivor->pid());
    ASSERT_NE(alive, nullptr);
    EXPECT_EQ(alive->tiles + dead->tiles, farm->tiles);
}

TEST_F(FarmFaultsTest, SigtermedWorkerGivesTilesBackAndExitsCleanly) {
    const std::string endpoint = dir_.Endpoint("farm.ipc");
    auto leaving = StartWorker(endpoint, {kSlow});
    auto staying = StartWorker(endpoint, {kSlow});
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    options.deadAfterSeconds = 30;  // a goodbye, not the timeout, must requeue its tiles
    bool stopped = false;
    options.onProgress = [&](const FarmProgress& p) {
        if (!stopped && p.tilesDone >= 10) {
            leaving->Signal(SIGTERM);
            stopped = true;
        }
    };
    util::Stopwatch clock;
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_LT(clock.Seconds(), 20.0);
    EXPECT_TRUE(SameBytes(farm->image, LocalImage()));
    const WorkerStats* left = FindWorker(*farm, leaving->pid());
    ASSERT_NE(left, nullptr);
    EXPECT_EQ(left->state, "left");
    std::optional<int> status = leaving->Wait(5);
    ASSERT_TRUE(status.has_value());
    EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0);
}

// On a loaded machine the late worker can take longer to start than the local one takes to
// finish the render, so the local one is stopped (SIGSTOP) from the moment the late one is
// started until the late one has tiles in the image: the render cannot end before it joins,
// however slow its start. The local one's heartbeats stop meanwhile, so the liveness window
// is wide enough for any start.
TEST_F(FarmFaultsTest, WorkerJoiningMidRenderGetsTiles) {
    const std::string endpoint = dir_.Endpoint("remote.ipc");
    FarmOptions options = TestOptions();
    options.localWorkers = 1;
    options.localWorkerArgs = {kSlow};
    options.listen = endpoint;
    options.previewPath = dir_.path() + "/preview.png";
    options.previewSeconds = 0.2;
    options.deadAfterSeconds = 120;
    options.workerTimeoutSeconds = 120;
    constexpr double kLongestStartSeconds = 60;  // then the local one goes on regardless
    std::unique_ptr<ChildProcess> late;
    int doneWhenJoined = -1;
    pid_t paused = 0;
    double pausedAt = 0;
    options.onProgress = [&](const FarmProgress& p) {
        if (!late && p.tilesDone >= 5) {
            for (const WorkerStats& w : p.workers) {
                if (w.local) paused = w.pid;
            }
            ASSERT_GT(paused, 0);
            kill(paused, SIGSTOP);
            pausedAt = p.elapsedSeconds;
            late = StartWorker(endpoint);
            doneWhenJoined = p.tilesDone;
            return;
        }
        if (paused == 0) return;
        bool lateHasTiles = false;
        for (const WorkerStats& w : p.workers) {
            if (late && w.pid == late->pid() && w.tiles > 0) lateHasTiles = true;
        }
        if (lateHasTiles || p.elapsedSeconds - pausedAt > kLongestStartSeconds) {
            kill(paused, SIGCONT);
            paused = 0;
        }
    };
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    if (paused != 0) kill(paused, SIGCONT);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    ASSERT_TRUE(late);
    EXPECT_LT(doneWhenJoined, farm->tiles);
    EXPECT_TRUE(SameBytes(farm->image, LocalImage()));
    const WorkerStats* joined = FindWorker(*farm, late->pid());
    ASSERT_NE(joined, nullptr);
    EXPECT_GT(joined->tiles, 0);
    EXPECT_FALSE(joined->local);
    // The preview was written (last at the end, complete) with the image's size.
    Expected<image::Image> preview = image::ReadImage(options.previewPath);
    ASSERT_TRUE(preview.ok()) << preview.status().message();
    EXPECT_EQ(preview->width, 96);
    EXPECT_EQ(preview->height, 72);
    // Released, a worker without --once goes back to waiting for the next coordinator.
    EXPECT_FALSE(late->Wait(0.5).has_value());
}

TEST_F(FarmFaultsTest, SameSceneTwiceShipsTheBundleOnce) {
    const std::string endpoint = dir_.Endpoint("remote.ipc");
    auto worker = StartWorker(endpoint);
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    Expected<FarmOutput> first =
        coordinator::RenderOnFarm(TestBundle(), SmallSettings(16), options);
    ASSERT_TRUE(first.ok()) << first.status().message();
    EXPECT_EQ(first->bundlesSent, 1);
    Expected<FarmOutput> second =
        coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_TRUE(second.ok()) << second.status().message();
    EXPECT_EQ(second->bundlesSent, 0);  // the worker kept it by hash
    EXPECT_TRUE(SameBytes(second->image, LocalImage()));
    ASSERT_EQ(second->workers.size(), 1u);
    EXPECT_EQ(second->workers[0].pid, worker->pid());
}

TEST_F(FarmFaultsTest, WorkerOfAnotherMathVariantIsWarnedAboutNamingBoth) {
    const std::string endpoint = dir_.Endpoint("remote.ipc");
    const std::string other = farm::MathVariant() == "fma" ? "sse2" : "fma";
    // Two workers: one claims the other variant, one is as this machine (no warning for it).
    auto claiming = StartWorker(endpoint, {"--test-math-variant", other});
    auto plain = StartWorker(endpoint);
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    options.waitForWorkers = 2;  // both have joined, and been checked, before any tile
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_EQ(farm->workers.size(), 2u);
    EXPECT_TRUE(SameBytes(farm->image, LocalImage()));  // the same machine, whatever it claims
    ASSERT_EQ(farm->warnings.size(), 1u);
    const std::string& warning = farm->warnings[0];
    EXPECT_NE(warning.find(other + " math code"), std::string::npos) << warning;
    EXPECT_NE(warning.find("its " + farm::MathVariant() + " code"), std::string::npos) << warning;
}

TEST_F(FarmFaultsTest, OtherProtocolVersionIsRefusedNamingBothVersions) {
    const std::string endpoint = dir_.Endpoint("remote.ipc");
    const std::string log = dir_.path() + "/worker.log";
    auto stranger = StartWorker(endpoint, {"--test-protocol-version", "99"}, "warn", log);
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    options.workerTimeoutSeconds = 1.5;
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_FALSE(farm.ok());
    const std::string& message = farm.status().message();
    EXPECT_NE(message.find("protocol version 99"), std::string::npos) << message;
    EXPECT_NE(message.find("version " + std::to_string(farm::kProtocolVersion)), std::string::npos)
        << message;
    std::optional<int> status = stranger->Wait(5);
    ASSERT_TRUE(status.has_value());
    EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 3);
    const std::string said = ReadFile(log);
    EXPECT_NE(said.find("refused"), std::string::npos) << said;
    EXPECT_NE(said.find("99"), std::string::npos) << said;
}

// The coordinator reads the bundle's scene itself (for the result checks), so a missing asset
// the parser reads fails the render before any worker is asked.
TEST_F(FarmFaultsTest, MissingAssetFailsTheRenderNamingIt) {
    SceneBundle bundle;
    bundle.mainFile = "broken.sdl";
    bundle.files[bundle.mainFile] =
        "camera { eye 0 1 5  look_at 0 0 0 }\n"
        "material wood { texture \"missing-wood.png\" }\n"
        "sphere { center 0 0 0  radius 1  material wood }\n";
    FarmOptions options = TestOptions();
    options.localWorkers = 1;
    util::Stopwatch clock;
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(bundle, SmallSettings(16), options);
    ASSERT_FALSE(farm.ok());
    EXPECT_LT(clock.Seconds(), 8.0);
    const std::string& message = farm.status().message();
    EXPECT_NE(message.find("cannot load the scene"), std::string::npos) << message;
    EXPECT_NE(message.find("missing-wood.png"), std::string::npos) << message;
}

TEST_F(FarmFaultsTest, NoWorkerWithinTheTimeoutFailsCleanly) {
    FarmOptions options = TestOptions();
    options.listen = dir_.Endpoint("nobody.ipc");
    options.workerTimeoutSeconds = 0.5;
    util::Stopwatch clock;
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_FALSE(farm.ok());
    EXPECT_LT(clock.Seconds(), 5.0);
    EXPECT_NE(farm.status().message().find("no rayfarm-worker joined within 0.5 s"),
              std::string::npos)
        << farm.status().message();
}

TEST_F(FarmFaultsTest, LocalWorkersThatCannotStartFailFast) {
    FarmOptions options = TestOptions();
    options.localWorkers = 2;
    options.workerBinary = "/nonexistent/rayfarm-worker";
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_FALSE(farm.ok());
    EXPECT_NE(farm.status().message().find("/nonexistent/rayfarm-worker"), std::string::npos);

    // A binary that runs but exits at once (bad arguments): no waiting out the timeout.
    options.workerBinary = WorkerBinary();
    options.localWorkerArgs = {"--no-such-flag"};
    options.workerTimeoutSeconds = 60;
    util::Stopwatch clock;
    farm = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_FALSE(farm.ok());
    EXPECT_LT(clock.Seconds(), 10.0);
    EXPECT_NE(farm.status().message().find("exited with status 2"), std::string::npos)
        << farm.status().message();
}

// A worker whose every tile fails: its tiles are retried on the healthy worker, and after
// maxTileAttempts failures it gets no more work. The image is unaffected.
TEST_F(FarmFaultsTest, FailingWorkerIsBannedAndItsTilesRetriedElsewhere) {
    const std::string endpoint = dir_.Endpoint("remote.ipc");
    auto broken = StartWorker(endpoint, {"--test-fail-every-tile"});
    auto healthy = StartWorker(endpoint, {"--test-tile-delay-ms=5"});
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    options.waitForWorkers = 2;  // the broken one surely gets tiles
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_TRUE(SameBytes(farm->image, LocalImage()));
    const WorkerStats* banned = FindWorker(*farm, broken->pid());
    ASSERT_NE(banned, nullptr);
    EXPECT_EQ(banned->state, "banned");
    EXPECT_EQ(banned->tiles, 0);
    // Banned at maxTileAttempts failures; the jobs it already held fail too.
    EXPECT_GE(farm->tileFailures, options.maxTileAttempts);
    EXPECT_LE(farm->tileFailures, options.maxTileAttempts + options.creditsPerWorker);
    const WorkerStats* good = FindWorker(*farm, healthy->pid());
    ASSERT_NE(good, nullptr);
    EXPECT_EQ(good->tiles, farm->tiles);
}

// Garbage and stray messages from a peer are logged and answered; the render goes on.
TEST_F(FarmFaultsTest, MalformedMessagesAreAnsweredNotFatal) {
    const std::string endpoint = dir_.Endpoint("remote.ipc");
    FarmOptions options = TestOptions();
    options.localWorkers = 1;
    options.localWorkerArgs = {kSlow};
    options.listen = endpoint;
    zmq::context_t context;
    zmq::socket_t rogue(context, zmq::socket_type::dealer);
    net::ConfigureSocket(rogue);
    int answers = 0;
    bool sent = false;
    options.onProgress = [&](const FarmProgress& p) {
        if (!sent && p.tilesDone >= 2) {
            rogue.connect(endpoint);
            rogue.send(zmq::str_buffer("\x08\xff\xff\xff not protobuf"), zmq::send_flags::none);
            proto::Envelope result;  // a result from a stranger that never said hello
            result.mutable_tile_result()->mutable_key()->set_tile_index(3);
            net::Send(rogue, result, nullptr);
            sent = true;
        }
        net::Incoming in;
        while (sent && net::Receive(rogue, &in, nullptr)) {
            if (in.status.ok() && in.envelope.has_protocol_error()) ++answers;
        }
    };
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(TestBundle(), SmallSettings(8), options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_TRUE(SameBytes(farm->image, LocalImage()));
    EXPECT_EQ(answers, 2);
}

}  // namespace
}  // namespace rayfarm::farmtest
