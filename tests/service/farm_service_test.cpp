// The farm service (coordinator/farm_service.h) end to end, in this process, against a real
// SQLite store and real rayfarm-worker processes: jobs written into the store the way the HTTP
// API writes them are rendered, their tiles recorded, and the images assembled from the store
// are the single-process image, bit for bit; a service stopped mid-job and started again on the
// same store renders no recorded tile twice; pause, cancel and a job that cannot load are kept
// apart from the other jobs.

#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <set>
#include <thread>
#include <tuple>
#include <utility>

#include <nlohmann/json.hpp>

#include "api/http_api.h"
#include "api/job_image.h"
#include "common/farm/convert.h"
#include "common/render/filter.h"
#include "common/util/wakeup.h"
#include "coordinator/farm_service.h"
#include "proto/rayfarm.pb.h"
#include "service/blob_hash.h"
#include "service/farm_status.h"
#include "service/job_store.h"
#include "tests/farm_test_util.h"

namespace rayfarm {
namespace {

using farmtest::LocalImage;
using farmtest::SameBytes;
using farmtest::SmallSettings;
using farmtest::TempDir;
using farmtest::TestBundle;
using service::JobId;
using service::JobState;
using service::JobStore;

constexpr double kJobSeconds = 90;  // bound on any one wait; a job here takes a second or two

int TileCountOf(const render::RenderSettings& settings) {
    render::Filter filter(settings.filter, settings.samplesPerAxis, settings.filterSigma);
    return render::FrameLayout(settings, filter).tileCount();
}

// A job as the HTTP API creates one: every file a blob, the settings as the wire's message.
JobId Submit(JobStore& store, const farm::SceneBundle& bundle,
             const render::RenderSettings& settings, const std::string& name, int priority = 0) {
    service::NewJob job;
    job.name = name;
    job.owner = "test";
    job.priority = priority;
    proto::RenderSettings message;
    farm::ToProto(settings, &message);
    job.settings = message.SerializeAsString();
    job.bundle.mainFile = bundle.mainFile;
    job.bundle.format = bundle.format == scene::SceneFormat::kNff ? "nff" : "sdl";
    for (const auto& [fileName, bytes] : bundle.files) {
        Expected<service::BlobPut> put = store.PutBlob(bytes);
        EXPECT_TRUE(put.ok());
        job.bundle.files.push_back({fileName, put->hash});
    }
    job.tileCount = TileCountOf(settings);
    Expected<JobId> id = store.CreateJob(job);
    EXPECT_TRUE(id.ok()) << id.status().message();
    return *id;
}

// The image of a finished job, from its recorded tiles alone, as the API serves it.
image::Image ImageOf(JobStore& store, JobId id, const render::RenderSettings& settings) {
    Expected<image::Image> image = api::AssembleFinalImage(store, id, settings);
    EXPECT_TRUE(image.ok()) << image.status().message();
    return image.ok() ? std::move(*image) : image::Image();
}

JobState StateOf(JobStore& store, JobId id) {
    Expected<std::optional<service::Job>> job = store.GetJob(id);
    EXPECT_TRUE(job.ok() && *job);
    return (*job)->summary.state;
}

// Polls until `done` holds or the bound passes; false then.
template <typename Done>
bool WaitFor(Done done, double seconds = kJobSeconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
        if (done()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
}

// A service on `store` in a thread of this process, stopped and joined when it goes.
class RunningService {
public:
    RunningService(JobStore& store, service::FarmStatusBoard& status,
                   std::vector<std::string> workerArgs = {}, int workers = 2,
                   coordinator::ServeOptions serve = {})
        : changed_(std::move(*util::Wakeup::Create())) {
        options_ = farmtest::TestOptions();
        options_.localWorkers = workers;
        options_.localWorkerArgs = std::move(workerArgs);
        thread_ = std::thread([&, this, serve] {
            result_ = coordinator::ServeFarm(store, status, options_, serve, &changed_, &stop_);
        });
    }
    ~RunningService() { (void)Stop(); }
    Status Stop() {
        stop_ = true;
        if (thread_.joinable()) thread_.join();
        return result_;
    }
    // As the HTTP API does after each change it makes to the store.
    void Changed() { changed_.Raise(); }

private:
    coordinator::FarmOptions options_;
    util::Wakeup changed_;
    std::atomic<bool> stop_{false};
    Status result_ = Status::Ok();
    std::thread thread_;
};

TEST(FarmService, RendersEveryJobOfTheStoreToTheSingleProcessImage) {
    TempDir dir;
    Expected<JobStore> store = JobStore::Open(dir.path() + "/state");
    ASSERT_TRUE(store.ok()) << store.status().message();
    // Two jobs of the same picture cut in different tiles: the tile size never changes the
    // image, so both must be LocalImage's bytes.
    const JobId first = Submit(*store, TestBundle(), SmallSettings(8), "eights");
    const JobId second = Submit(*store, TestBundle(), SmallSettings(16), "sixteens");
    service::FarmStatusBoard status;
    RunningService service(*store, status);
    ASSERT_TRUE(WaitFor([&] {
        return StateOf(*store, first) == JobState::kDone &&
               StateOf(*store, second) == JobState::kDone;
    }));
    ASSERT_TRUE(service.Stop().ok());
    EXPECT_TRUE(SameBytes(ImageOf(*store, first, SmallSettings(8)), LocalImage()));
    EXPECT_TRUE(SameBytes(ImageOf(*store, second, SmallSettings(16)), LocalImage()));
    // The history says how each got there.
    Expected<std::vector<service::StateChange>> history = store->History(first);
    ASSERT_TRUE(history.ok());
    ASSERT_EQ(history->size(), 3u);  // created, running, done
    EXPECT_EQ(history->back().to, JobState::kDone);
    // The live status saw the workers, and the events the tiles.
    const service::FarmStatus seen = status.Latest();
    EXPECT_EQ(seen.tilesAccepted, TileCountOf(SmallSettings(8)) + TileCountOf(SmallSettings(16)));
    size_t tileEvents = 0;
    for (const service::FarmEvent& e : status.EventsAfter(0, 100000, {}).events) {
        tileEvents += e.kind == "tile";
    }
    EXPECT_EQ(tileEvents, size_t(seen.tilesAccepted));
}

TEST(FarmService, AStoppedServiceContinuesWhereItWasAndRendersNoRecordedTileAgain) {
    TempDir dir;
    const std::string state = dir.path() + "/state";
    const render::RenderSettings settings = SmallSettings(8);
    JobId id = 0;
    std::set<int64_t> recordedBefore;
    {
        Expected<JobStore> store = JobStore::Open(state);
        ASSERT_TRUE(store.ok());
        id = Submit(*store, TestBundle(), settings, "interrupted");
        service::FarmStatusBoard status;
        // Slow workers, so the service is stopped with the job half done.
        RunningService service(*store, status, {"--test-tile-delay-ms=100"});
        ASSERT_TRUE(WaitFor([&] {
            Expected<std::vector<int64_t>> done = store->TileIndices(id);
            return done.ok() && done->size() >= 5;
        }));
        ASSERT_TRUE(service.Stop().ok());
        Expected<std::vector<int64_t>> done = store->TileIndices(id);
        ASSERT_TRUE(done.ok());
        recordedBefore.insert(done->begin(), done->end());
        ASSERT_LT(int(recordedBefore.size()), TileCountOf(settings));
        EXPECT_EQ(StateOf(*store, id), JobState::kRunning);
    }
    Expected<JobStore> store = JobStore::Open(state);  // as after a restart
    ASSERT_TRUE(store.ok());
    service::FarmStatusBoard status;
    RunningService service(*store, status);
    ASSERT_TRUE(WaitFor([&] { return StateOf(*store, id) == JobState::kDone; }));
    ASSERT_TRUE(service.Stop().ok());
    EXPECT_TRUE(SameBytes(ImageOf(*store, id, settings), LocalImage()));
    for (const service::FarmEvent& e : status.EventsAfter(0, 100000, {}).events) {
        if (e.kind != "tile") continue;
        EXPECT_EQ(recordedBefore.count(std::stoll(e.detail)), 0u)
            << "tile " << e.detail << " was recorded before the restart and rendered again";
    }
}

TEST(FarmService, APausedJobWaitsACanceledOneEndsAndTheOthersGoOn) {
    TempDir dir;
    Expected<JobStore> store = JobStore::Open(dir.path() + "/state");
    ASSERT_TRUE(store.ok());
    const JobId paused = Submit(*store, TestBundle(), SmallSettings(8), "paused");
    const JobId canceled = Submit(*store, TestBundle(), SmallSettings(8), "canceled");
    ASSERT_EQ(*store->SetState(paused, JobState::kPaused, "by test"), service::Outcome::kApplied);
    ASSERT_EQ(*store->SetState(canceled, JobState::kCanceled, "by test"),
              service::Outcome::kApplied);
    const JobId other = Submit(*store, TestBundle(), SmallSettings(16), "other");
    service::FarmStatusBoard status;
    RunningService service(*store, status);
    ASSERT_TRUE(WaitFor([&] { return StateOf(*store, other) == JobState::kDone; }));
    EXPECT_EQ(StateOf(*store, paused), JobState::kPaused);
    EXPECT_TRUE(store->TileIndices(paused)->empty());
    EXPECT_TRUE(store->TileIndices(canceled)->empty());
    // Resumed (as the API does it: back to queued), it finishes.
    ASSERT_EQ(*store->SetState(paused, JobState::kQueued, "by test"), service::Outcome::kApplied);
    service.Changed();
    ASSERT_TRUE(WaitFor([&] { return StateOf(*store, paused) == JobState::kDone; }));
    ASSERT_TRUE(service.Stop().ok());
    EXPECT_EQ(StateOf(*store, canceled), JobState::kCanceled);
    EXPECT_TRUE(SameBytes(ImageOf(*store, paused, SmallSettings(8)), LocalImage()));
}

TEST(FarmService, AJobPausedMidRenderLeavesTheBoardAndResumesToTheSameImage) {
    TempDir dir;
    Expected<JobStore> store = JobStore::Open(dir.path() + "/state");
    ASSERT_TRUE(store.ok());
    const JobId id = Submit(*store, TestBundle(), SmallSettings(8), "paused midway");
    service::FarmStatusBoard status;
    RunningService service(*store, status, {"--test-tile-delay-ms=50"});
    ASSERT_TRUE(WaitFor([&] { return store->TileIndices(id)->size() >= 5; }));
    ASSERT_EQ(*store->SetState(id, JobState::kPaused, "by test"), service::Outcome::kApplied);
    service.Changed();
    // Its copies in flight come back, and it holds nothing on the board any more.
    ASSERT_TRUE(WaitFor([&] { return status.Latest().jobs.empty(); }));
    const size_t recorded = store->TileIndices(id)->size();
    ASSERT_LT(int(recorded), TileCountOf(SmallSettings(8)));
    ASSERT_EQ(*store->SetState(id, JobState::kQueued, "by test"), service::Outcome::kApplied);
    service.Changed();
    ASSERT_TRUE(WaitFor([&] { return StateOf(*store, id) == JobState::kDone; }));
    ASSERT_TRUE(service.Stop().ok());
    EXPECT_TRUE(SameBytes(ImageOf(*store, id, SmallSettings(8)), LocalImage()));
}

TEST(FarmService, AJobWhoseSceneDoesNotLoadFailsWithItsReasonAndTheServiceGoesOn) {
    TempDir dir;
    Expected<JobStore> store = JobStore::Open(dir.path() + "/state");
    ASSERT_TRUE(store.ok());
    farm::SceneBundle broken = TestBundle();
    broken.files[broken.mainFile] = "camera { this is not a scene";
    const JobId bad = Submit(*store, broken, SmallSettings(8), "broken");
    const JobId good = Submit(*store, TestBundle(), SmallSettings(8), "good");
    service::FarmStatusBoard status;
    RunningService service(*store, status);
    ASSERT_TRUE(WaitFor([&] { return StateOf(*store, good) == JobState::kDone; }));
    ASSERT_TRUE(service.Stop().ok());
    EXPECT_EQ(StateOf(*store, bad), JobState::kFailed);
    Expected<std::vector<service::StateChange>> history = store->History(bad);
    ASSERT_TRUE(history.ok());
    EXPECT_NE(history->back().reason.find(broken.mainFile), std::string::npos)
        << history->back().reason;
}

TEST(FarmService, RestartsLocalWorkersThatDieAndTheJobEndsWithTheSameImage) {
    TempDir dir;
    Expected<JobStore> store = JobStore::Open(dir.path() + "/state");
    ASSERT_TRUE(store.ok());
    const render::RenderSettings settings = SmallSettings(8);
    const JobId id = Submit(*store, TestBundle(), settings, "survivor");
    service::FarmStatusBoard status;
    RunningService service(*store, status, {"--test-tile-delay-ms=100"});
    // Once the job is under way, every local worker is killed as a crash would.
    std::set<int> killed;
    ASSERT_TRUE(WaitFor([&] {
        Expected<std::vector<int64_t>> done = store->TileIndices(id);
        if (!done.ok() || done->size() < 3) return false;
        for (const service::WorkerStatus& w : status.Latest().workers) {
            if (w.state == "working" || w.state == "idle") killed.insert(w.pid);
        }
        return killed.size() == 2;
    }));
    for (int pid : killed) ASSERT_EQ(kill(pid, SIGKILL), 0);
    // The service starts others in their place, and they finish the job.
    ASSERT_TRUE(WaitFor([&] { return StateOf(*store, id) == JobState::kDone; }));
    std::set<int> finishers;
    for (const service::WorkerStatus& w : status.Latest().workers) {
        if (w.state == "working" || w.state == "idle") finishers.insert(w.pid);
    }
    ASSERT_TRUE(service.Stop().ok());
    EXPECT_EQ(finishers.size(), 2u);
    for (int pid : finishers) EXPECT_EQ(killed.count(pid), 0u) << "pid " << pid;
    EXPECT_TRUE(SameBytes(ImageOf(*store, id, settings), LocalImage()));
}

// The loop reads the store when woken, not only on its timer: with the timer an hour away, a
// job submitted while the service runs (as the API submits one: into the store, then the
// wake-up) is rendered, paused and resumed on the wake-up alone.
TEST(FarmService, TheWakeUpMakesTheLoopReadTheStoreAtOnce) {
    TempDir dir;
    Expected<JobStore> store = JobStore::Open(dir.path() + "/state");
    ASSERT_TRUE(store.ok());
    service::FarmStatusBoard status;
    coordinator::ServeOptions serve;
    serve.readStoreSeconds = 3600;
    RunningService service(*store, status, {"--test-tile-delay-ms=50"}, 2, serve);
    ASSERT_TRUE(WaitFor([&] { return status.LastTick().has_value(); }));  // past its first read
    const JobId id = Submit(*store, TestBundle(), SmallSettings(8), "woken");
    service.Changed();
    ASSERT_TRUE(WaitFor([&] { return store->TileIndices(id)->size() >= 3; }));
    ASSERT_EQ(*store->SetState(id, JobState::kPaused, "by test"), service::Outcome::kApplied);
    service.Changed();
    ASSERT_TRUE(WaitFor([&] { return status.Latest().jobs.empty(); }));  // off the board
    ASSERT_EQ(*store->SetState(id, JobState::kQueued, "by test"), service::Outcome::kApplied);
    service.Changed();
    ASSERT_TRUE(WaitFor([&] { return StateOf(*store, id) == JobState::kDone; }));
    ASSERT_TRUE(service.Stop().ok());
    EXPECT_TRUE(SameBytes(ImageOf(*store, id, SmallSettings(8)), LocalImage()));
}

// GET /api/health over the real loop: not ready before the loop runs, ok once it ticks, and
// 503 naming the loop once it has stopped (its thread returned) while the HTTP side still
// answers, as it would for a loop stuck in a call that never returns.
TEST(FarmService, TheHealthCheckFollowsTheLoopsTicks) {
    TempDir dir;
    Expected<JobStore> store = JobStore::Open(dir.path() + "/state");
    ASSERT_TRUE(store.ok());
    service::FarmStatusBoard status;
    api::HttpApiOptions http;
    http.port = 0;
    http.loopStaleSeconds = 2;  // 40 of the loop's polls
    api::HttpApi server(*store, status, http, nullptr);
    ASSERT_TRUE(server.Start().ok());
    httplib::Client client("127.0.0.1", server.Port());
    client.set_connection_timeout(5);
    client.set_read_timeout(10);
    const auto health = [&] {
        httplib::Result r = client.Get("/api/health");
        if (!r) return std::pair(0, std::string());
        const nlohmann::json body = nlohmann::json::parse(r->body, nullptr, false);
        return std::pair(r->status,
                         body.is_object() ? body.value("error", std::string()) : "not JSON");
    };
    const auto [before, why] = health();
    EXPECT_EQ(before, 503);
    EXPECT_NE(why.find("not started"), std::string::npos) << why;

    auto service = std::make_unique<RunningService>(*store, status);
    ASSERT_TRUE(WaitFor([&] { return health().first == 200; }));
    ASSERT_TRUE(service->Stop().ok());
    int code = 0;
    std::string stopped;
    ASSERT_TRUE(WaitFor([&] {
        std::tie(code, stopped) = health();
        return code == 503;
    }));
    EXPECT_NE(stopped.find("has not ticked"), std::string::npos) << stopped;
    service.reset();
    server.Stop();
}

}  // namespace
}  // namespace rayfarm
