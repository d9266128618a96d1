// A peer that speaks the farm protocol and lies: forged pixels, counts and failures. Each lie
// is caught before it touches the image, the peer is blocked for the rest of the render, and
// the image is the single-process one. Endpoints are ipc:// in a private folder only.
#include <gtest/gtest.h>

#include <atomic>
#include <limits>
#include <thread>
#include <zmq.hpp>

#include "common/farm/convert.h"
#include "common/farm/protocol.h"
#include "common/net/framing.h"
#include "common/render/filter.h"
#include "common/render/local_renderer.h"
#include "coordinator/farm.h"
#include "tests/farm_test_util.h"

namespace rayfarm::farmtest {
namespace {

using coordinator::FarmOptions;
using coordinator::FarmOutput;

enum class Lie {
    kNanPixel,         // a white tile with one NaN
    kMissingPixel,     // one interior pixel short
    kNegativePartial,  // a border partial below zero
    kTooManyCameraRays,
    kForgedBundleError,  // "nobody can load this scene", for tile -1: once aborted a render
    kForgedTileFailure,  // every job "fails"
};

// The pid the forger claims in its hello, so the test can find it among the workers.
constexpr int kForgerPid = 999999;

// A white tile of exactly the right shape for `job`, then bent by `lie`.
proto::Envelope ForgedAnswer(const proto::TileJob& job, Lie lie) {
    const farm::TileKey key = farm::FromProto(job.key());
    if (lie == Lie::kForgedBundleError) {
        return farm::TileFailedMessage(farm::TileKey{key.renderId, -1, 0},
                                       "no worker can load this scene", farm::TileFailure::kBundle);
    }
    if (lie == Lie::kForgedTileFailure) {
        return farm::TileFailedMessage(key, std::string(5000, 'x') + "\n\x1b[2J",
                                       farm::TileFailure::kTile);
    }
    Expected<render::RenderSettings> settings = farm::FromProto(job.settings());
    const render::Filter filter(settings->filter, settings->samplesPerAxis,
                                settings->filterSigma);
    const render::FrameLayout layout(settings->width, settings->height, settings->tileSize,
                                     filter);
    render::TileResult result;
    result.tileIndex = key.tileIndex;
    result.rect = layout.Tile(key.tileIndex);
    for (int y = result.rect.y0; y < result.rect.y1; ++y) {
        for (int x = result.rect.x0; x < result.rect.x1; ++x) {
            if (layout.IsInterior(result.rect, x, y)) result.interiorPixels.push_back(Color(1.0f));
        }
    }
    layout.ForEachBorderPartial(result.rect,
                                [&](int, int, int) { result.borderPartials.push_back(Color(1.0f)); });
    result.rays.camera = uint64_t(result.rect.pixels()) * uint64_t(layout.samplesPerPixel());
    switch (lie) {
        case Lie::kNanPixel:
            result.interiorPixels.at(0).x = std::numeric_limits<float>::quiet_NaN();
            break;
        case Lie::kMissingPixel:
            result.interiorPixels.pop_back();
            break;
        case Lie::kNegativePartial:
            result.borderPartials.at(0).y = -1.0f;
            break;
        case Lie::kTooManyCameraRays:
            result.rays.camera += 1;
            break;
        default:
            break;
    }
    proto::Envelope envelope;
    farm::ToProto(result, key, envelope.mutable_tile_result());
    return envelope;
}

// The forger: says hello, asks for two jobs and answers every one with `lie`, heartbeating
// until the test stops it.
class Forger {
public:
    Forger(const std::string& endpoint, Lie lie)
        : socket_(context_, zmq::socket_type::dealer), thread_([this, endpoint, lie] {
              Run(endpoint, lie);
          }) {}
    ~Forger() {
        stop_ = true;
        thread_.join();
    }
    int jobs() const { return jobs_; }

private:
    void Run(const std::string& endpoint, Lie lie) {
        net::ConfigureSocket(socket_);
        socket_.connect(endpoint);
        proto::Envelope hello;
        hello.mutable_hello()->set_protocol_version(farm::kProtocolVersion);
        hello.mutable_hello()->set_build_id(farm::BuildId());  // a perfect disguise
        hello.mutable_hello()->set_math_variant(farm::MathVariant());
        hello.mutable_hello()->set_host("forger");
        hello.mutable_hello()->set_pid(kForgerPid);
        hello.mutable_hello()->set_threads(1);
        net::Send(socket_, hello, nullptr);
        while (!stop_) {
            zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
            zmq::poll(&item, 1, std::chrono::milliseconds(50));
            net::Incoming in;
            while (net::Receive(socket_, &in, nullptr)) {
                if (!in.status.ok()) continue;
                if (in.envelope.has_welcome()) {
                    proto::Envelope credit;
                    credit.mutable_credit()->set_count(2);
                    net::Send(socket_, credit, nullptr);
                } else if (in.envelope.has_tile_job()) {
                    ++jobs_;
                    net::Send(socket_, ForgedAnswer(in.envelope.tile_job(), lie), nullptr);
                }
            }
            proto::Envelope beat;
            beat.mutable_heartbeat();
            net::Send(socket_, beat, nullptr);
        }
    }

    zmq::context_t context_;
    zmq::socket_t socket_;
    std::atomic<bool> stop_{false};
    std::atomic<int> jobs_{0};
    std::thread thread_;
};

class ForgedResultsTest : public ::testing::TestWithParam<Lie> {
protected:
    static void SetUpTestSuite() {
        world_ = new render::World(LoadWorld(ScenePath()));
        Expected<farm::SceneBundle> bundle =
            farm::BundleFromDisk(ScenePath(), scene::SceneFormat::kSdl);
        ASSERT_TRUE(bundle.ok()) << bundle.status().message();
        bundle_ = new farm::SceneBundle(std::move(*bundle));
        local_ = new image::Image(render::RenderLocal(*world_, SmallSettings(8), 2).image);
    }
    static void TearDownTestSuite() {
        delete world_;
        delete bundle_;
        delete local_;
    }

    static render::World* world_;
    static farm::SceneBundle* bundle_;
    static image::Image* local_;
    TempDir dir_;
};
render::World* ForgedResultsTest::world_ = nullptr;
farm::SceneBundle* ForgedResultsTest::bundle_ = nullptr;
image::Image* ForgedResultsTest::local_ = nullptr;

TEST_P(ForgedResultsTest, TheLieIsRejectedTheLiarBlockedAndTheImageUnchanged) {
    const std::string endpoint = dir_.Endpoint("farm.ipc");
    FarmOptions options = TestOptions();
    options.listen = endpoint;
    options.waitForWorkers = 2;  // the forger surely gets jobs
    auto honest = StartWorker(endpoint);
    Forger forger(endpoint, GetParam());
    Expected<FarmOutput> farm = coordinator::RenderOnFarm(*bundle_, SmallSettings(8), options);
    ASSERT_TRUE(farm.ok()) << farm.status().message();
    EXPECT_TRUE(SameBytes(farm->image, *local_));
    EXPECT_GE(forger.jobs(), 1);
    const coordinator::WorkerStats* liar = FindWorker(*farm, kForgerPid);
    ASSERT_NE(liar, nullptr);
    EXPECT_EQ(liar->state, "banned");
    EXPECT_EQ(liar->tiles, 0);
    const bool forgedResult = GetParam() != Lie::kForgedBundleError &&
                              GetParam() != Lie::kForgedTileFailure;
    if (forgedResult) {
        EXPECT_EQ(farm->resultsRejected, 1) << "one bad result blocks the peer";
    }
    const coordinator::WorkerStats* good = FindWorker(*farm, honest->pid());
    ASSERT_NE(good, nullptr);
    EXPECT_EQ(good->tiles, farm->tiles);
}

INSTANTIATE_TEST_SUITE_P(EveryLie, ForgedResultsTest,
                         ::testing::Values(Lie::kNanPixel, Lie::kMissingPixel,
                                           Lie::kNegativePartial, Lie::kTooManyCameraRays,
                                           Lie::kForgedBundleError, Lie::kForgedTileFailure));

}  // namespace
}  // namespace rayfarm::farmtest
