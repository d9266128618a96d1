#include "worker/render_thread.h"

#include <gtest/gtest.h>

#include <thread>

#include "common/farm/convert.h"
#include "worker/test_scenes.h"

namespace rayfarm::worker {
namespace {

render::RenderSettings TinySettings() {
    render::RenderSettings s;
    s.width = 32;
    s.height = 24;
    s.samplesPerAxis = 1;
    s.maxDepth = 3;
    s.seed = 11;
    s.tileSize = 16;  // 2 x 2 tiles
    return s;
}

// One render thread over a queue, its answers read here.
class RenderThreadTest : public ::testing::Test {
protected:
    ~RenderThreadTest() override { StopThread(); }

    void StartThread(RenderHooks hooks = {}) {
        thread_ = std::thread(
            [this, hooks] { RenderThread(queue_, context_, results_, hooks, 0).Run(); });
    }
    void StopThread() {
        queue_.Stop();
        if (thread_.joinable()) thread_.join();
    }

    Job JobFor(std::shared_ptr<CachedBundle> bundle, int tile) {
        Job job;
        job.key = {99, tile, 1};
        job.settings = TinySettings();
        job.bundle = std::move(bundle);
        job.workerId = "w-test";
        return job;
    }

    // The next answer, or an empty envelope when none comes within `timeout`.
    proto::Envelope NextAnswer(std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
        zmq::pollitem_t item{results_.socket().handle(), 0, ZMQ_POLLIN, 0};
        proto::Envelope envelope;
        if (zmq::poll(&item, 1, timeout) == 0) return envelope;
        uint64_t generation = 0;
        zmq::message_t frame;
        if (!results_.TryReceive(&generation, &frame)) return envelope;
        EXPECT_EQ(generation, queue_.generation());
        EXPECT_TRUE(envelope.ParseFromArray(frame.data(), int(frame.size())));
        return envelope;
    }

    std::shared_ptr<CachedBundle> sphere_ =
        std::make_shared<CachedBundle>("sphere", testing::SphereBundle());
    zmq::context_t context_;
    ResultChannel results_{context_};
    JobQueue queue_;
    std::thread thread_;
};

TEST_F(RenderThreadTest, AnswersAJobWithTheTileALocalRenderProduces) {
    StartThread();
    queue_.Push(JobFor(sphere_, 3));
    proto::Envelope answer = NextAnswer();
    ASSERT_TRUE(answer.has_tile_result()) << answer.DebugString();
    const proto::TileResult& tile = answer.tile_result();
    EXPECT_EQ(tile.key().render_id(), 99u);
    EXPECT_EQ(tile.key().tile_index(), 3);
    EXPECT_EQ(tile.key().attempt(), 1);

    // The same bytes as a renderer over the same world: the farm's image is the local one.
    render::TileRenderer local(*sphere_->world(), TinySettings());
    proto::TileResult expected;
    farm::ToProto(local.Render(3), farm::TileKey{99, 3, 1}, &expected);
    EXPECT_EQ(tile.interior_pixels(), expected.interior_pixels());
    EXPECT_EQ(tile.border_partials(), expected.border_partials());
}

TEST_F(RenderThreadTest, AnswersEveryJobInTheOrderQueued) {
    StartThread();
    for (int tile = 0; tile < 4; ++tile) queue_.Push(JobFor(sphere_, tile));
    for (int tile = 0; tile < 4; ++tile) {
        proto::Envelope answer = NextAnswer();
        ASSERT_TRUE(answer.has_tile_result());
        EXPECT_EQ(answer.tile_result().key().tile_index(), tile);
    }
}

TEST_F(RenderThreadTest, ATileOutOfRangeFailsWithoutRendering) {
    StartThread();
    queue_.Push(JobFor(sphere_, 4));
    proto::Envelope answer = NextAnswer();
    ASSERT_TRUE(answer.has_tile_failed());
    EXPECT_EQ(answer.tile_failed().message(), "tile index 4 out of range (4 tiles)");
    EXPECT_FALSE(answer.tile_failed().bundle_error());
}

TEST_F(RenderThreadTest, ABundleThatCannotLoadFailsEveryJobWithItsError) {
    StartThread();
    auto broken = std::make_shared<CachedBundle>("broken", testing::MissingTextureBundle());
    queue_.Push(JobFor(broken, 0));
    queue_.Push(JobFor(broken, 1));
    for (int tile = 0; tile < 2; ++tile) {
        proto::Envelope answer = NextAnswer();
        ASSERT_TRUE(answer.has_tile_failed());
        EXPECT_EQ(answer.tile_failed().key().tile_index(), tile);
        EXPECT_TRUE(answer.tile_failed().bundle_error());
        EXPECT_NE(answer.tile_failed().message().find("missing-wood.png"), std::string::npos);
    }
}

TEST_F(RenderThreadTest, TheFailEveryTileHookFailsTiles) {
    StartThread({.tileDelayMs = 0, .failEveryTile = true});
    queue_.Push(JobFor(sphere_, 0));
    proto::Envelope answer = NextAnswer();
    ASSERT_TRUE(answer.has_tile_failed());
    EXPECT_EQ(answer.tile_failed().message(), "injected failure (--test-fail-every-tile)");
    EXPECT_FALSE(answer.tile_failed().bundle_error());
}

TEST_F(RenderThreadTest, ACopyCancelledWhileRenderingIsAnsweredCancelled) {
    // A huge delay holds the tile after rendering until the cancel arrives.
    StartThread({.tileDelayMs = 600000, .failEveryTile = false});
    queue_.Push(JobFor(sphere_, 2));
    while (queue_.size() > 0) std::this_thread::yield();
    EXPECT_FALSE(queue_.Cancel({99, 2, 1}));
    proto::Envelope answer = NextAnswer();
    ASSERT_TRUE(answer.has_tile_failed()) << answer.DebugString();
    EXPECT_TRUE(answer.tile_failed().cancelled());
    EXPECT_EQ(answer.tile_failed().key().tile_index(), 2);
}

TEST_F(RenderThreadTest, AStopDuringTheDelaySendsNothing) {
    StartThread({.tileDelayMs = 600000, .failEveryTile = false});
    queue_.Push(JobFor(sphere_, 0));
    while (queue_.size() > 0) std::this_thread::yield();
    StopThread();
    EXPECT_FALSE(NextAnswer(std::chrono::milliseconds(100)).has_tile_result());
}

}  // namespace
}  // namespace rayfarm::worker
