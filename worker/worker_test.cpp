#include "worker/worker.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <future>

#include "common/farm/bundle.h"
#include "common/farm/convert.h"
#include "common/net/framing.h"
#include "common/util/stopwatch.h"
#include "worker/test_scenes.h"

namespace rayfarm::worker {
namespace {

// The worker's side of the protocol against a scripted coordinator on a ROUTER socket.
class WorkerTest : public ::testing::Test {
protected:
    WorkerTest() {
        endpoint_ =
            "ipc://" + ::testing::TempDir() + "worker-test-" + std::to_string(getpid()) + ".ipc";
        net::ConfigureSocket(router_);
        router_.bind(endpoint_);
    }
    ~WorkerTest() override {
        if (!worker_.valid()) return;
        // A test that failed midway: end the worker rather than hang (RequestStop sticks for
        // the rest of this process, so it is the last resort).
        if (worker_.wait_for(std::chrono::seconds(1)) != std::future_status::ready) RequestStop();
        worker_.wait();
    }

    void StartWorker(int threads, double deadAfterSeconds = 5) {
        WorkerOptions options;
        options.connect = endpoint_;
        options.threads = threads;
        options.limits = limits_;
        options.deadAfterSeconds = deadAfterSeconds;
        options.once = true;  // a Release ends it
        worker_ = std::async(std::launch::async, [options] { return RunWorker(options); });
    }

    // The next message other than a heartbeat; fails the test after 20 s.
    proto::Envelope Next() {
        util::Stopwatch clock;
        while (clock.Seconds() < 20) {
            zmq::pollitem_t item{router_.handle(), 0, ZMQ_POLLIN, 0};
            zmq::poll(&item, 1, std::chrono::milliseconds(100));
            net::Incoming incoming;
            while (net::ReceiveFrom(router_, &incoming, &counters_)) {
                EXPECT_TRUE(incoming.status.ok()) << incoming.status.message();
                peer_ = incoming.peer;
                if (!incoming.envelope.has_heartbeat()) return incoming.envelope;
            }
        }
        ADD_FAILURE() << "no message from the worker";
        return {};
    }

    void Send(const proto::Envelope& envelope) {
        ASSERT_TRUE(net::SendTo(router_, peer_, envelope, &counters_));
    }

    void Welcome(int creditsPerThread, double deadAfterSeconds = 0) {
        proto::Envelope welcome;
        welcome.mutable_welcome()->set_worker_id("w7");
        welcome.mutable_welcome()->set_credits_per_thread(creditsPerThread);
        if (deadAfterSeconds > 0) {
            welcome.mutable_welcome()->set_heartbeat_seconds(deadAfterSeconds / 4);
            welcome.mutable_welcome()->set_dead_after_seconds(deadAfterSeconds);
        }
        Send(welcome);
    }

    // Reads and drops what the worker sends for `seconds`, as a coordinator that does not
    // answer; returns the hellos among it. peer_ becomes the latest sender.
    int Ignore(double seconds) {
        int hellos = 0;
        util::Stopwatch clock;
        while (clock.Seconds() < seconds) {
            zmq::pollitem_t item{router_.handle(), 0, ZMQ_POLLIN, 0};
            zmq::poll(&item, 1, std::chrono::milliseconds(50));
            net::Incoming incoming;
            while (net::ReceiveFrom(router_, &incoming, &counters_)) {
                peer_ = incoming.peer;
                hellos += incoming.envelope.has_hello() ? 1 : 0;
            }
        }
        return hellos;
    }

    static render::RenderSettings SmallSettings() {
        render::RenderSettings settings;
        settings.width = 32;
        settings.height = 16;
        settings.samplesPerAxis = 1;
        settings.tileSize = 16;
        return settings;
    }

    void SendJob(int tile, const std::string& bundleHash,
                 const render::RenderSettings& settings = SmallSettings()) {
        proto::Envelope envelope;
        proto::TileJob* job = envelope.mutable_tile_job();
        job->mutable_key()->set_render_id(5);
        job->mutable_key()->set_tile_index(tile);
        job->mutable_key()->set_attempt(0);
        job->set_bundle_hash(bundleHash);
        farm::ToProto(settings, job->mutable_settings());
        Send(envelope);
    }

    void SendCancel(int tile) {
        proto::Envelope envelope;
        envelope.mutable_cancel_tile()->mutable_key()->set_render_id(5);
        envelope.mutable_cancel_tile()->mutable_key()->set_tile_index(tile);
        envelope.mutable_cancel_tile()->mutable_key()->set_attempt(0);
        Send(envelope);
    }

    int Release() {
        proto::Envelope release;
        release.mutable_release()->set_render_id(5);
        Send(release);
        EXPECT_EQ(worker_.wait_for(std::chrono::seconds(20)), std::future_status::ready);
        return worker_.get();
    }

    std::string endpoint_;
    zmq::context_t context_;
    zmq::socket_t router_{context_, zmq::socket_type::router};
    net::WireCounters counters_;
    std::string peer_;
    std::future<int> worker_;
    JobLimits limits_;  // the worker's own, for the next StartWorker
};

TEST_F(WorkerTest, SaysHelloAndGivesCreditsForEveryThreadOnceWelcomed) {
    StartWorker(3);
    proto::Envelope hello = Next();
    ASSERT_TRUE(hello.has_hello());
    EXPECT_EQ(hello.hello().protocol_version(), farm::kProtocolVersion);
    EXPECT_EQ(hello.hello().threads(), 3);
    Welcome(4);
    proto::Envelope credit = Next();
    ASSERT_TRUE(credit.has_credit());
    EXPECT_EQ(credit.credit().count(), 12);
    EXPECT_EQ(Release(), kExitOk);
}

// A rogue coordinator's huge credits_per_thread would overflow threads x credits and let it
// queue without bound: the worker asks for at most 16 jobs a thread.
TEST_F(WorkerTest, CapsTheCreditsARogueCoordinatorAsksFor) {
    StartWorker(3);
    ASSERT_TRUE(Next().has_hello());
    Welcome(1 << 30);
    proto::Envelope credit = Next();
    ASSERT_TRUE(credit.has_credit());
    EXPECT_EQ(credit.credit().count(), 3 * 16);
    EXPECT_EQ(Release(), kExitOk);
}

TEST_F(WorkerTest, FetchesABundleOnceAndAnswersEveryJobExactlyOnce) {
    const farm::SceneBundle bundle = testing::SphereBundle();
    const std::string hash = farm::BundleHash(bundle);
    StartWorker(1);
    ASSERT_TRUE(Next().has_hello());
    Welcome(2);
    ASSERT_TRUE(Next().has_credit());

    SendJob(0, hash);
    proto::Envelope request = Next();
    ASSERT_TRUE(request.has_bundle_request());
    EXPECT_EQ(request.bundle_request().hash(), hash);
    SendJob(1, hash);  // parked behind the same request
    // Cancelled while parked: answered at once, so its credit comes back.
    SendCancel(1);
    proto::Envelope cancelled = Next();
    ASSERT_TRUE(cancelled.has_tile_failed()) << cancelled.DebugString();
    EXPECT_EQ(cancelled.tile_failed().key().tile_index(), 1);
    EXPECT_TRUE(cancelled.tile_failed().cancelled());

    proto::Envelope bundleMessage;
    farm::ToProto(bundle, hash, bundleMessage.mutable_bundle());
    Send(bundleMessage);
    proto::Envelope result = Next();
    ASSERT_TRUE(result.has_tile_result()) << result.DebugString();
    EXPECT_EQ(result.tile_result().key().render_id(), 5u);
    EXPECT_EQ(result.tile_result().key().tile_index(), 0);

    // Cached now: the next job renders without asking again.
    SendJob(1, hash);
    proto::Envelope second = Next();
    ASSERT_TRUE(second.has_tile_result()) << second.DebugString();
    EXPECT_EQ(second.tile_result().key().tile_index(), 1);
    EXPECT_EQ(Release(), kExitOk);
}

TEST_F(WorkerTest, AJobWithBadSettingsFailsWithoutFetchingItsBundle) {
    StartWorker(1);
    ASSERT_TRUE(Next().has_hello());
    Welcome(2);
    ASSERT_TRUE(Next().has_credit());
    proto::Envelope envelope;
    envelope.mutable_tile_job()->mutable_key()->set_render_id(5);
    envelope.mutable_tile_job()->mutable_key()->set_tile_index(0);
    envelope.mutable_tile_job()->set_bundle_hash("none");
    envelope.mutable_tile_job()->mutable_settings()->set_width(-1);
    Send(envelope);
    proto::Envelope failed = Next();
    ASSERT_TRUE(failed.has_tile_failed()) << failed.DebugString();
    EXPECT_FALSE(failed.tile_failed().bundle_error());
    EXPECT_FALSE(failed.tile_failed().cancelled());
    EXPECT_EQ(Release(), kExitOk);
}

// A --once worker whose coordinator dies (or whose Release is lost) must not live on for
// ever: it exits once its coordinator has been silent for the window the Welcome set. Before a
// first Welcome it keeps waiting, as a batch job's workers started beside their coordinator.
TEST_F(WorkerTest, AOnceWorkerExitsWhenItsCoordinatorIsGoneForItsLivenessWindow) {
    StartWorker(1, /*deadAfterSeconds=*/0.3);
    ASSERT_TRUE(Next().has_hello());
    // Unanswered, it says hello again on fresh connections instead of giving up.
    EXPECT_GE(Ignore(1.5), 1);
    ASSERT_EQ(worker_.wait_for(std::chrono::seconds(0)), std::future_status::timeout);
    ASSERT_TRUE(Next().has_hello());  // a fresh connection, answered at once

    Welcome(2, /*deadAfterSeconds=*/1.0);
    ASSERT_TRUE(Next().has_credit());
    // Now the coordinator goes quiet: no heartbeat, no Release.
    util::Stopwatch silence;
    ASSERT_EQ(worker_.wait_for(std::chrono::seconds(15)), std::future_status::ready);
    EXPECT_GE(silence.Seconds(), 0.9);
    EXPECT_EQ(worker_.get(), kExitCoordinatorLost);
}

// A rogue coordinator's tile of 4096x4096 pixels at 64x64 samples is in range of every wire
// check and once ended the worker in std::bad_alloc (768 GiB). The worker refuses it on its own
// memory limit, before fetching the bundle, and serves the next honest job.
TEST_F(WorkerTest, RefusesATileItsMemoryCannotHoldAndServesTheNextJob) {
    const farm::SceneBundle bundle = testing::SphereBundle();
    const std::string hash = farm::BundleHash(bundle);
    limits_.maxDepth = 16;
    StartWorker(1);
    ASSERT_TRUE(Next().has_hello());
    Welcome(2);
    ASSERT_TRUE(Next().has_credit());

    render::RenderSettings huge = SmallSettings();
    huge.width = huge.height = huge.tileSize = 4096;
    huge.samplesPerAxis = 64;
    SendJob(0, hash, huge);
    proto::Envelope refused = Next();
    ASSERT_TRUE(refused.has_tile_failed()) << refused.DebugString();
    EXPECT_EQ(refused.tile_failed().key().tile_index(), 0);
    EXPECT_FALSE(refused.tile_failed().bundle_error());
    EXPECT_FALSE(refused.tile_failed().cancelled());
    EXPECT_NE(refused.tile_failed().message().find("refused"), std::string::npos);
    EXPECT_NE(refused.tile_failed().message().find("--max-tile-memory"), std::string::npos)
        << refused.tile_failed().message();

    // Deeper than this worker's owner allows (the wire admits 64).
    render::RenderSettings deep = SmallSettings();
    deep.maxDepth = 40;
    SendJob(1, hash, deep);
    proto::Envelope tooDeep = Next();
    ASSERT_TRUE(tooDeep.has_tile_failed()) << tooDeep.DebugString();
    EXPECT_NE(tooDeep.tile_failed().message().find("max depth 40"), std::string::npos)
        << tooDeep.tile_failed().message();

    SendJob(1, hash);
    ASSERT_TRUE(Next().has_bundle_request());
    proto::Envelope bundleMessage;
    farm::ToProto(bundle, hash, bundleMessage.mutable_bundle());
    Send(bundleMessage);
    proto::Envelope result = Next();
    ASSERT_TRUE(result.has_tile_result()) << result.DebugString();
    EXPECT_EQ(result.tile_result().key().tile_index(), 1);
    EXPECT_EQ(Release(), kExitOk);
}

}  // namespace
}  // namespace rayfarm::worker
