#include "api/http_api.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "api/output_image.h"
#include "api/test_server.h"
#include "common/render/local_renderer.h"
#include "common/scene/file_source.h"
#include "common/scene/load_world.h"
#include "service/blob_hash.h"
#include "web/dashboard_assets.h"

namespace rayfarm::api {
namespace {

using test::BodyJson;
using test::TestServer;
using Json = nlohmann::json;

constexpr const char* kJson = "application/json";

TEST(HttpApiBlobs, TellsWhichAreMissingAndStoresByHash) {
    TestServer server;
    auto client = server.Client();
    const std::string bytes = "some asset bytes";
    const std::string hash = service::BlobHash(bytes);
    const std::string other = service::BlobHash("never uploaded");

    httplib::Result missing =
        client->Post("/api/blobs/missing", Json{{"hashes", {hash, other}}}.dump(), kJson);
    ASSERT_TRUE(missing);
    EXPECT_EQ(missing->status, 200);
    EXPECT_EQ(BodyJson(missing).at("missing"), (Json{hash, other}));

    httplib::Result put = client->Put(("/api/blobs/" + hash).c_str(), bytes, "text/plain");
    ASSERT_TRUE(put);
    EXPECT_EQ(put->status, 201);
    httplib::Result again = client->Put(("/api/blobs/" + hash).c_str(), bytes, "text/plain");
    ASSERT_TRUE(again);
    EXPECT_EQ(again->status, 200);

    missing = client->Post("/api/blobs/missing", Json{{"hashes", {hash, other}}}.dump(), kJson);
    ASSERT_TRUE(missing);
    EXPECT_EQ(BodyJson(missing).at("missing"), (Json{other}));
}

TEST(HttpApiBlobs, RefusesBytesOfAnotherHashAMalformedHashAndTooManyBytes) {
    HttpApiOptions options;
    options.maxBlobBytes = 1000;
    TestServer server(options);
    auto client = server.Client();
    httplib::Result wrong =
        client->Put(("/api/blobs/" + service::BlobHash("a")).c_str(), "b", "text/plain");
    ASSERT_TRUE(wrong);
    EXPECT_EQ(wrong->status, 400);
    EXPECT_NE(BodyJson(wrong).at("error").get<std::string>().find("SHA-256"), std::string::npos);

    httplib::Result badName = client->Put("/api/blobs/not-a-hash", "b", "text/plain");
    ASSERT_TRUE(badName);
    EXPECT_EQ(badName->status, 400);

    const std::string big(5000, 'x');
    httplib::Result tooBig =
        client->Put(("/api/blobs/" + service::BlobHash(big)).c_str(), big, "text/plain");
    ASSERT_TRUE(tooBig);
    EXPECT_EQ(tooBig->status, 413);
    EXPECT_EQ(server.store().BlobCount().value(), 0);

    httplib::Result badList = client->Post("/api/blobs/missing", R"({"hashes":[1]})", kJson);
    ASSERT_TRUE(badList);
    EXPECT_EQ(badList->status, 400);
}

TEST(HttpApiSubmit, CreatesAQueuedJobWithItsTileCountAndTellsTheLoop) {
    TestServer server;
    const uint64_t eventsBefore = server.board().LastSequence();
    const service::JobId id = server.Submit("first", 3);
    ASSERT_GT(id, 0);
    EXPECT_EQ(server.changes(), 1);
    service::EventBatch events =
        server.board().EventsAfter(eventsBefore, 10, std::chrono::milliseconds(0));
    ASSERT_EQ(events.events.size(), 1u);
    EXPECT_EQ(events.events[0].kind, "job");
    EXPECT_EQ(events.events[0].job, id);
    EXPECT_EQ(events.events[0].detail, "created");

    Expected<std::optional<service::Job>> job = server.store().GetJob(id);
    ASSERT_TRUE(job.ok() && job->has_value());
    EXPECT_EQ((*job)->summary.name, "first");
    EXPECT_EQ((*job)->summary.priority, 3);
    EXPECT_EQ((*job)->summary.tileCount, 3 * 2);  // 40x30 in tiles of 16
    EXPECT_EQ((*job)->bundle.mainFile, test::kMainFile);

    httplib::Result got = server.Client()->Get(("/api/jobs/" + std::to_string(id)).c_str());
    ASSERT_TRUE(got);
    EXPECT_EQ(got->status, 200);
    const Json detail = BodyJson(got);
    EXPECT_EQ(detail.at("state"), "queued");
    EXPECT_EQ(detail.at("settings").at("width"), 40);
    EXPECT_EQ(detail.at("settings").at("spp"), 1);
    // A key the request left out takes the scene's value (features.sdl: light_samples 2).
    EXPECT_EQ(detail.at("settings").at("max-depth"), 3);
    EXPECT_EQ(detail.at("history").size(), 1u);
    EXPECT_TRUE(detail.at("history")[0].at("from").is_null());
    EXPECT_TRUE(detail.at("activity").is_null());
}

TEST(HttpApiSubmit, MissingBlobsAre409ListingThem) {
    TestServer server;
    httplib::Result created =
        server.Client()->Post("/api/jobs", test::SubmissionBody().dump(), kJson);
    ASSERT_TRUE(created);
    EXPECT_EQ(created->status, 409);
    const Json body = BodyJson(created);
    ASSERT_TRUE(body.contains("missing"));
    Json expected = Json::array();
    for (const auto& [name, bytes] : test::SceneFiles()) {
        expected.push_back(service::BlobHash(bytes));
    }
    EXPECT_EQ(body.at("missing"), expected);
    EXPECT_EQ(server.changes(), 0);
}

TEST(HttpApiSubmit, BadJsonBadSettingsAndABrokenSceneAre400) {
    TestServer server;
    server.Submit();  // stores the blobs
    auto client = server.Client();
    auto post = [&](const std::string& body) {
        httplib::Result r = client->Post("/api/jobs", body, kJson);
        return r ? std::make_pair(r->status, BodyJson(r).value("error", std::string()))
                 : std::make_pair(0, std::string());
    };
    EXPECT_EQ(post("{not json").first, 400);
    EXPECT_EQ(post("").first, 400);
    EXPECT_EQ(post(std::string(100, '[')).first, 400);  // too deep, never parsed
    EXPECT_EQ(post("[]").first, 400);

    Json badSettings = test::SubmissionBody();
    badSettings["settings"]["spp"] = 0;
    auto [status, error] = post(badSettings.dump());
    EXPECT_EQ(status, 400);
    EXPECT_NE(error.find("\"spp\""), std::string::npos) << error;

    Json noMain = test::SubmissionBody();
    noMain["bundle"]["mainFile"] = "other.sdl";
    EXPECT_EQ(post(noMain.dump()).first, 400);

    // A scene that does not parse: its file:line:column.
    const std::string broken = "sphere { center 0 0 0 radius }\n";
    ASSERT_TRUE(
        client->Put(("/api/blobs/" + service::BlobHash(broken)).c_str(), broken, "text/plain"));
    Json brokenScene = test::SubmissionBody();
    brokenScene["bundle"]["files"] = {
        {{"name", "broken.sdl"}, {"hash", service::BlobHash(broken)}}};
    brokenScene["bundle"]["mainFile"] = "broken.sdl";
    std::tie(status, error) = post(brokenScene.dump());
    EXPECT_EQ(status, 400);
    EXPECT_NE(error.find("broken.sdl:1:"), std::string::npos) << error;
}

TEST(HttpApiSubmit, ABodyOverTheLimitIs413) {
    HttpApiOptions options;
    options.maxJsonBytes = 4096;
    TestServer server(options);
    Json body = test::SubmissionBody();
    body["name"] = std::string(8000, 'n');
    httplib::Result r = server.Client()->Post("/api/jobs", body.dump(), kJson);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 413);
    // Over every limit: httplib refuses it before a handler runs, with the same JSON.
    options.maxJsonBytes = 100;
    options.maxBlobBytes = 100;
    TestServer tight(options);
    r = tight.Client()->Post("/api/jobs", body.dump(), kJson);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 413);
    EXPECT_TRUE(BodyJson(r).contains("error"));
}

TEST(HttpApiJobs, UnknownJobsAre404) {
    TestServer server;
    auto client = server.Client();
    for (const char* path : {"/api/jobs/7", "/api/jobs/99999999999999999999999",
                             "/api/jobs/7/preview.png", "/api/jobs/7/image"}) {
        httplib::Result r = client->Get(path);
        ASSERT_TRUE(r) << path;
        EXPECT_EQ(r->status, 404) << path;
        EXPECT_TRUE(BodyJson(r).contains("error")) << path;
    }
    for (const char* verb : {"pause", "resume", "cancel"}) {
        httplib::Result r = client->Post((std::string("/api/jobs/7/") + verb).c_str(), "", kJson);
        ASSERT_TRUE(r);
        EXPECT_EQ(r->status, 404) << verb;
    }
    httplib::Result r = client->Put("/api/jobs/7/priority", R"({"priority":1})", kJson);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 404);
}

// A reply's header and body go out apart; with Nagle on, the body of every reply on a kept-alive
// connection waited for the client's delayed ACK (40 ms on Linux): 25 requests a second at most.
TEST(HttpApiJobs, KeptAliveRequestsAreNotHeldByNagle) {
    TestServer server;
    auto client = server.Client();
    client->set_keep_alive(true);
    std::vector<double> milliseconds;
    for (int i = 0; i < 21; ++i) {
        const auto start = std::chrono::steady_clock::now();
        httplib::Result r = client->Get("/api/jobs?limit=1");
        ASSERT_TRUE(r);
        ASSERT_EQ(r->status, 200);
        milliseconds.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count());
    }
    std::sort(milliseconds.begin(), milliseconds.end());
    // Well under a millisecond on a quiet machine; the median stays far below 40 ms on a busy one.
    EXPECT_LT(milliseconds[milliseconds.size() / 2], 20.0);
}

TEST(HttpApiJobs, PauseResumeCancelFollowTheStateGraph) {
    TestServer server;
    const service::JobId id = server.Submit();
    auto client = server.Client();
    const std::string base = "/api/jobs/" + std::to_string(id);
    auto post = [&](const std::string& verb) {
        httplib::Result r = client->Post((base + "/" + verb).c_str(), "", kJson);
        return r ? std::make_pair(r->status, BodyJson(r)) : std::make_pair(0, Json());
    };
    auto [status, job] = post("pause");
    EXPECT_EQ(status, 200);
    EXPECT_EQ(job.at("state"), "paused");
    std::tie(status, job) = post("pause");  // already so: the same answer, nothing changed
    EXPECT_EQ(status, 200);
    std::tie(status, job) = post("resume");
    EXPECT_EQ(status, 200);
    EXPECT_EQ(job.at("state"), "queued");
    std::tie(status, job) = post("cancel");
    EXPECT_EQ(status, 200);
    EXPECT_EQ(job.at("state"), "canceled");
    std::tie(status, job) = post("resume");
    EXPECT_EQ(status, 409);
    EXPECT_NE(job.at("error").get<std::string>().find("canceled"), std::string::npos);
    std::tie(status, job) = post("pause");
    EXPECT_EQ(status, 409);
    EXPECT_EQ(server.changes(), 1 + 3);  // created, paused, resumed, canceled

    Expected<std::vector<service::StateChange>> history = server.store().History(id);
    ASSERT_TRUE(history.ok());
    ASSERT_EQ(history->size(), 4u);
    EXPECT_NE((*history)[1].reason.find("paused through the API"), std::string::npos);
}

TEST(HttpApiJobs, StateChangesAreNotReachableByGet) {
    TestServer server;
    const service::JobId id = server.Submit();
    auto client = server.Client();
    for (const char* verb : {"pause", "resume", "cancel", "priority"}) {
        httplib::Result r = client->Get(("/api/jobs/" + std::to_string(id) + "/" + verb).c_str());
        ASSERT_TRUE(r);
        EXPECT_TRUE(r->status == 404 || r->status == 405) << verb << " " << r->status;
    }
    EXPECT_EQ(server.store().GetJob(id).value()->summary.state, service::JobState::kQueued);
}

TEST(HttpApiJobs, PriorityChangesUntilTheJobIsFinished) {
    TestServer server;
    const service::JobId id = server.Submit();
    auto client = server.Client();
    const std::string path = "/api/jobs/" + std::to_string(id) + "/priority";
    httplib::Result r = client->Put(path.c_str(), R"({"priority": 9})", kJson);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    EXPECT_EQ(BodyJson(r).at("priority"), 9);
    for (const char* bad : {"{}", R"({"priority":"high"})", R"({"priority":1.5})", "nope"}) {
        r = client->Put(path.c_str(), bad, kJson);
        ASSERT_TRUE(r);
        EXPECT_EQ(r->status, 400) << bad;
    }
    ASSERT_TRUE(client->Post(("/api/jobs/" + std::to_string(id) + "/cancel").c_str(), "", kJson));
    r = client->Put(path.c_str(), R"({"priority": 1})", kJson);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 409);
}

TEST(HttpApiJobs, PagesStayStableWhileJobsArrive) {
    TestServer server;
    std::vector<service::JobId> ids;
    for (int i = 0; i < 5; ++i) ids.push_back(server.Submit("job " + std::to_string(i)));
    auto client = server.Client();
    httplib::Result first = client->Get("/api/jobs?limit=2");
    ASSERT_TRUE(first);
    ASSERT_EQ(first->status, 200);
    Json page = BodyJson(first);
    ASSERT_EQ(page.at("jobs").size(), 2u);
    EXPECT_EQ(page.at("jobs")[0].at("id"), ids[0]);
    EXPECT_EQ(page.at("jobs")[1].at("id"), ids[1]);
    // New jobs arrive between two pages: the next page starts where the last one ended.
    server.Submit("late 1");
    server.Submit("late 2");
    std::vector<service::JobId> seen = {ids[0], ids[1]};
    while (!page.at("next").is_null()) {
        httplib::Result next = client->Get(
            ("/api/jobs?limit=2&after=" + std::to_string(page.at("next").get<int64_t>())).c_str());
        ASSERT_TRUE(next);
        page = BodyJson(next);
        for (const Json& job : page.at("jobs")) seen.push_back(job.at("id"));
    }
    ASSERT_EQ(seen.size(), 7u);
    for (size_t i = 1; i < seen.size(); ++i) EXPECT_LT(seen[i - 1], seen[i]);

    httplib::Result newest = client->Get("/api/jobs?limit=1&order=newest");
    ASSERT_TRUE(newest);
    EXPECT_EQ(BodyJson(newest).at("jobs")[0].at("name"), "late 2");
    ASSERT_TRUE(
        client->Post(("/api/jobs/" + std::to_string(ids[2]) + "/pause").c_str(), "", kJson));
    httplib::Result paused = client->Get("/api/jobs?state=paused");
    ASSERT_TRUE(paused);
    ASSERT_EQ(BodyJson(paused).at("jobs").size(), 1u);
    EXPECT_EQ(BodyJson(paused).at("jobs")[0].at("id"), ids[2]);
    for (const char* bad : {"/api/jobs?limit=0", "/api/jobs?limit=x", "/api/jobs?after=-1",
                            "/api/jobs?order=sideways", "/api/jobs?state=asleep"}) {
        httplib::Result r = client->Get(bad);
        ASSERT_TRUE(r);
        EXPECT_EQ(r->status, 400) << bad;
    }
}

TEST(HttpApiJobs, ListsTheLoopsActivity) {
    TestServer server;
    const service::JobId id = server.Submit();
    service::FarmStatus status;
    service::JobActivity activity;
    activity.id = id;
    activity.workers = 2;
    activity.tilesPerSecond = 4.5;
    activity.etaSeconds = 12;
    activity.tilesByWorker["w1"] = 3;
    status.jobs.push_back(activity);
    service::WorkerStatus worker;
    worker.id = "w1";
    worker.host = std::string("bad\xff utf-8");
    worker.state = "working";
    worker.job = id;
    status.workers.push_back(worker);
    status.workersAlive = 1;
    server.board().Publish(status);
    auto client = server.Client();
    httplib::Result list = client->Get("/api/jobs");
    ASSERT_TRUE(list);
    const Json job = BodyJson(list).at("jobs")[0];
    EXPECT_EQ(job.at("activity").at("workers"), 2);
    EXPECT_EQ(job.at("activity").at("etaSeconds"), 12.0);
    EXPECT_EQ(job.at("activity").at("tilesByWorker").at("w1"), 3);
    httplib::Result workers = client->Get("/api/workers");
    ASSERT_TRUE(workers);
    EXPECT_EQ(workers->status, 200);
    EXPECT_EQ(BodyJson(workers).at("workers")[0].at("job"), id);
    httplib::Result metrics = client->Get("/metrics");
    ASSERT_TRUE(metrics);
    EXPECT_EQ(metrics->status, 200);
    EXPECT_NE(metrics->body.find("rayfarm_jobs{state=\"queued\"} 1\n"), std::string::npos);
    EXPECT_NE(metrics->body.find("rayfarm_jobs{state=\"done\"} 0\n"), std::string::npos);
    EXPECT_NE(metrics->body.find("rayfarm_workers_alive 1\n"), std::string::npos);
}

// The image as `rayfarm render` writes it: the scene rendered in this process.
std::string LocalRenderBytes(const std::string& extension, image::Transfer transfer) {
    scene::MemoryFileSource files(test::SceneFiles());
    Expected<scene::LoadedWorld> world =
        scene::LoadWorld(test::kMainFile, scene::SceneFormat::kSdl, files);
    EXPECT_TRUE(world.ok());
    const render::RenderSettings settings = test::SmallSettings();
    render::RenderOutput out = render::RenderLocal(world->world, settings, 2, nullptr);
    Expected<std::string> bytes =
        EncodeImage(out.image, extension, RenderOutputOptions(test::kMainFile, settings, transfer));
    EXPECT_TRUE(bytes.ok());
    return bytes.ok() ? *bytes : std::string();
}

TEST(HttpApiImages, TheFinalImageIsTheLocalRendersBytes) {
    TestServer server;
    const service::JobId id = server.Submit();
    auto client = server.Client();
    const std::string base = "/api/jobs/" + std::to_string(id);
    httplib::Result early = client->Get((base + "/image").c_str());
    ASSERT_TRUE(early);
    EXPECT_EQ(early->status, 409);
    EXPECT_EQ(BodyJson(early).at("state"), "queued");

    server.RecordAllTiles(id, true);
    httplib::Result png = client->Get((base + "/image").c_str());
    ASSERT_TRUE(png);
    ASSERT_EQ(png->status, 200) << png->body;
    EXPECT_EQ(png->get_header_value("Content-Type"), "image/png");
    EXPECT_TRUE(png->body == LocalRenderBytes(".png", image::Transfer::kSrgb));
    httplib::Result linear = client->Get((base + "/image?format=png&transfer=linear").c_str());
    ASSERT_TRUE(linear);
    EXPECT_TRUE(linear->body == LocalRenderBytes(".png", image::Transfer::kLinear));
    httplib::Result bad = client->Get((base + "/image?format=gif").c_str());
    ASSERT_TRUE(bad);
    EXPECT_EQ(bad->status, 400);
}

TEST(HttpApiImages, ThePreviewShowsTheTilesRecordedSoFar) {
    TestServer server;
    const service::JobId id = server.Submit();
    auto client = server.Client();
    const std::string path = "/api/jobs/" + std::to_string(id) + "/preview.png";
    httplib::Result empty = client->Get(path.c_str());
    ASSERT_TRUE(empty);
    ASSERT_EQ(empty->status, 200);
    server.RecordAllTiles(id, false, 2);
    httplib::Result partial = client->Get(path.c_str());
    ASSERT_TRUE(partial);
    ASSERT_EQ(partial->status, 200);
    EXPECT_EQ(partial->get_header_value("Content-Type"), "image/png");
    Expected<image::Image> before = image::DecodeImage(empty->body, "preview.png");
    Expected<image::Image> after = image::DecodeImage(partial->body, "preview.png");
    ASSERT_TRUE(before.ok() && after.ok());
    EXPECT_EQ(after->width, 40);
    // The first tile's top-left pixel was grey and is rendered now; the last tile's is grey.
    const Color grey = before->at(0, 0);
    EXPECT_NE(after->at(0, 0), grey);
    EXPECT_EQ(after->at(39, 29), grey);
}

TEST(HttpApiToken, EveryRequestNeedsItWhenSet) {
    HttpApiOptions options;
    options.token = "s3cret-token";
    TestServer server(options);
    httplib::Result none = server.Client()->Get("/api/jobs");
    ASSERT_TRUE(none);
    EXPECT_EQ(none->status, 401);
    httplib::Result wrong = server.Client("s3cret-tokeN")->Get("/api/jobs");
    ASSERT_TRUE(wrong);
    EXPECT_EQ(wrong->status, 401);
    httplib::Result metrics = server.Client()->Get("/metrics");
    ASSERT_TRUE(metrics);
    EXPECT_EQ(metrics->status, 401);
    httplib::Result bearer = server.Client("s3cret-token")->Get("/api/jobs");
    ASSERT_TRUE(bearer);
    EXPECT_EQ(bearer->status, 200);
    httplib::Result cookie =
        server.Client()->Get("/api/jobs", {{"Cookie", "a=b; rayfarm_token=s3cret-token"}});
    ASSERT_TRUE(cookie);
    EXPECT_EQ(cookie->status, 200);
    httplib::Result post = server.Client()->Post("/api/jobs", test::SubmissionBody().dump(), kJson);
    ASSERT_TRUE(post);
    EXPECT_EQ(post->status, 401);
}

// The page is served without the token (it then asks for it); its data is not.
TEST(HttpApiDashboard, ServesThePageWithoutTheTokenAndNothingElse) {
    HttpApiOptions options;
    options.token = "s3cret-token";
    TestServer server(options);
    httplib::Result page = server.Client()->Get("/");
    ASSERT_TRUE(page);
    EXPECT_EQ(page->status, 200);
    EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
    EXPECT_EQ(page->body, std::string(web::DashboardAsset("/")->bytes));
    httplib::Result script = server.Client()->Get("/dashboard/dashboard.js");
    ASSERT_TRUE(script);
    EXPECT_EQ(script->status, 200);
    EXPECT_EQ(script->body, std::string(web::DashboardAsset("/dashboard/dashboard.js")->bytes));
    httplib::Result missing = server.Client()->Get("/dashboard/missing.js");
    ASSERT_TRUE(missing);
    EXPECT_EQ(missing->status, 401);  // not a dashboard file: it needs the token like any other
    httplib::Result missingWithToken = server.Client("s3cret-token")->Get("/dashboard/x.js");
    ASSERT_TRUE(missingWithToken);
    EXPECT_EQ(missingWithToken->status, 404);
    httplib::Result jobs = server.Client()->Get("/api/jobs");
    ASSERT_TRUE(jobs);
    EXPECT_EQ(jobs->status, 401);
}

// The health check reads the loop's ticks on the board: the test ticks it as the loop would,
// at the times it chooses. Asked without the token, and it says nothing of any job.
TEST(HttpApiHealth, SaysOkOnlyWhileTheLoopTicksAndNeedsNoToken) {
    HttpApiOptions options;
    options.token = "s3cret-token";
    options.loopStaleSeconds = 10;
    TestServer server(options);
    ASSERT_NE(server.Submit("a secret job name"), 0);
    const auto ask = [&] {
        httplib::Result r = server.Client()->Get("/api/health");
        EXPECT_TRUE(r);
        if (!r) return std::pair(0, Json());
        EXPECT_EQ(r->get_header_value("Content-Type"), kJson);
        EXPECT_EQ(r->body.find("secret"), std::string::npos) << r->body;
        return std::pair(r->status, BodyJson(r));
    };
    // Before the loop's first tick: not ready.
    auto [status, body] = ask();
    EXPECT_EQ(status, 503);
    EXPECT_EQ(body.value("status", ""), "unavailable");
    EXPECT_NE(body.value("error", "").find("has not started"), std::string::npos) << body;
    EXPECT_TRUE(body.at("secondsSinceTick").is_null());

    using Clock = service::FarmStatusBoard::Clock;
    server.board().Tick(Clock::now());
    std::tie(status, body) = ask();
    EXPECT_EQ(status, 200) << body;
    EXPECT_EQ(body.value("status", ""), "ok");
    EXPECT_GE(body.at("secondsSinceTick").get<double>(), 0.0);
    EXPECT_LT(body.at("secondsSinceTick").get<double>(), options.loopStaleSeconds);
    for (const auto& [key, value] : body.items()) {
        EXPECT_TRUE(key == "status" || key == "secondsSinceTick") << "tells " << key;
    }

    // The loop's last tick a minute ago: stuck, or gone.
    server.board().Tick(Clock::now() - std::chrono::seconds(60));
    std::tie(status, body) = ask();
    EXPECT_EQ(status, 503);
    EXPECT_NE(body.value("error", "").find("has not ticked for 60"), std::string::npos) << body;
    EXPECT_GE(body.at("secondsSinceTick").get<double>(), 60.0);

    // It ticks again: ok again. The token still guards everything else.
    server.board().Tick(Clock::now());
    EXPECT_EQ(ask().first, 200);
    httplib::Result jobs = server.Client()->Get("/api/jobs");
    ASSERT_TRUE(jobs);
    EXPECT_EQ(jobs->status, 401);
    httplib::Result post = server.Client()->Post("/api/health", "", kJson);
    ASSERT_TRUE(post);
    EXPECT_EQ(post->status, 401);
}

TEST(HttpApiToken, ANonLoopbackHostIsRefusedWithoutOne) {
    Expected<service::JobStore> store = service::JobStore::OpenInMemory();
    ASSERT_TRUE(store.ok());
    service::FarmStatusBoard board;
    HttpApiOptions options;
    options.host = "0.0.0.0";
    options.port = 0;
    HttpApi api(*store, board, options, nullptr);
    Status started = api.Start();
    EXPECT_FALSE(started.ok());
    EXPECT_NE(started.message().find("0.0.0.0:0"), std::string::npos) << started.message();
}

TEST(HttpApiToken, ABusyPortIsNamed) {
    TestServer first;
    Expected<service::JobStore> store = service::JobStore::OpenInMemory();
    ASSERT_TRUE(store.ok());
    service::FarmStatusBoard board;
    HttpApiOptions options;
    options.port = first.api().Port();
    HttpApi second(*store, board, options, nullptr);
    Status started = second.Start();
    EXPECT_FALSE(started.ok());
    EXPECT_NE(started.message().find("127.0.0.1:" + std::to_string(options.port)),
              std::string::npos);
}

// Reads an event stream on a thread of its own until it has seen `until` or gives up.
class StreamReader {
public:
    StreamReader(TestServer& server, httplib::Headers headers, std::string path = "/api/events")
        : board_(server.board()),
          thread_([this, &server, headers = std::move(headers), path = std::move(path)] {
              auto client = server.Client();
              client->set_read_timeout(5);
              httplib::Result r = client->Get(
                  path.c_str(), headers,
                  [this](const httplib::Response& res) {
                      std::lock_guard lock(mutex_);
                      status_ = res.status;
                      return true;
                  },
                  [this](const char* data, size_t length) {
                      std::lock_guard lock(mutex_);
                      text_.append(data, length);
                      return !done_;
                  });
              std::lock_guard lock(mutex_);
              if (r && status_ == 0) status_ = r->status;
              finished_ = true;
          }) {}
    ~StreamReader() {
        Stop();
        thread_.join();
    }
    // The reader stops at the next bytes it gets: an event wakes it.
    void Stop() {
        {
            std::lock_guard lock(mutex_);
            if (done_ || finished_) return;
            done_ = true;
        }
        service::FarmEvent wake;
        wake.kind = "worker";
        board_.Emit(wake);
    }
    // Waits up to 5 s for the text to hold `needle`.
    bool WaitFor(const std::string& needle) {
        for (int i = 0; i < 500; ++i) {
            {
                std::lock_guard lock(mutex_);
                if (text_.find(needle) != std::string::npos) return true;
                if (finished_) return false;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        return false;
    }
    int status() {
        for (int i = 0; i < 500; ++i) {
            {
                std::lock_guard lock(mutex_);
                if (status_ != 0) return status_;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        return 0;
    }
    std::string text() {
        std::lock_guard lock(mutex_);
        return text_;
    }

private:
    service::FarmStatusBoard& board_;
    std::mutex mutex_;
    std::string text_;
    int status_ = 0;
    bool done_ = false;
    bool finished_ = false;
    std::thread thread_;
};

service::FarmEvent TileEvent(service::JobId job, int tile) {
    service::FarmEvent event;
    event.kind = "tile";
    event.job = job;
    event.worker = "w1";
    event.detail = std::to_string(tile);
    return event;
}

TEST(HttpApiEvents, DeliversEmittedEvents) {
    TestServer server;
    StreamReader reader(server, {});
    ASSERT_EQ(reader.status(), 200);
    // The reader may connect after the first emit: emit until it shows.
    bool seen = false;
    for (int i = 0; i < 20 && !seen; ++i) {
        server.board().Emit(TileEvent(4, i));
        seen = reader.WaitFor("event: tile\ndata: ");
    }
    ASSERT_TRUE(seen) << reader.text();
    EXPECT_NE(reader.text().find("\"job\":4"), std::string::npos);
    EXPECT_NE(reader.text().find("id: "), std::string::npos);
}

TEST(HttpApiEvents, ContinuesAfterLastEventId) {
    TestServer server;
    for (int i = 1; i <= 3; ++i) server.board().Emit(TileEvent(1, i));  // ids 1, 2, 3
    StreamReader reader(server, {{"Last-Event-ID", "1"}});
    ASSERT_TRUE(reader.WaitFor("id: 3\n")) << reader.text();
    EXPECT_EQ(reader.text().find("id: 1\n"), std::string::npos);
    EXPECT_NE(reader.text().find("id: 2\n"), std::string::npos);
    StreamReader fromQuery(server, {}, "/api/events?after=2");
    ASSERT_TRUE(fromQuery.WaitFor("id: 3\n"));
    EXPECT_EQ(fromQuery.text().find("id: 2\n"), std::string::npos);
}

TEST(HttpApiEvents, SaysResyncWhenEventsWereMissed) {
    Expected<service::JobStore> store = service::JobStore::OpenInMemory();
    ASSERT_TRUE(store.ok());
    service::FarmStatusBoard board(2);  // keeps two events
    HttpApiOptions options;
    options.port = 0;
    HttpApi api(*store, board, options, nullptr);
    ASSERT_TRUE(api.Start().ok());
    for (int i = 1; i <= 5; ++i) board.Emit(TileEvent(1, i));
    httplib::Client client("127.0.0.1", api.Port());
    std::string text;
    client.Get("/api/events?after=1", [&](const char* data, size_t length) {
        text.append(data, length);
        return text.find("id: 5\n") == std::string::npos;
    });
    EXPECT_NE(text.find("event: resync"), std::string::npos) << text;
    EXPECT_NE(text.find("id: 5\n"), std::string::npos) << text;
}

TEST(HttpApiEvents, CapsTheReadersAndStopsWithOneOpen) {
    HttpApiOptions options;
    options.maxEventStreams = 1;
    auto server = std::make_unique<TestServer>(options);
    auto reader = std::make_unique<StreamReader>(*server, httplib::Headers{});
    ASSERT_EQ(reader->status(), 200);
    httplib::Result second = server->Client()->Get("/api/events");
    ASSERT_TRUE(second);
    EXPECT_EQ(second->status, 503);
    // Stop is bounded while a reader is connected.
    const auto start = std::chrono::steady_clock::now();
    server->api().Stop();
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(3));
    reader.reset();
}

TEST(HttpApiHostile, GarbageNeverCrashesTheService) {
    TestServer server;
    httplib::Client raw("127.0.0.1", server.api().Port());
    raw.set_read_timeout(5);
    // A chunked body: no length to bound it by. The service answers 411 and closes without
    // reading the body, so on a loaded machine the client can still be writing when the
    // connection goes, and sees no answer at all: a few tries, each of which must be a 411.
    int answered = 0;
    for (int attempt = 0; attempt < 5 && answered == 0; ++attempt) {
        httplib::Result chunked = raw.Post(
            "/api/jobs",
            [](size_t offset, httplib::DataSink& sink) {
                if (offset == 0) sink.write("{\"a\":1}", 7);
                sink.done();
                return true;
            },
            kJson);
        if (!chunked) continue;
        ++answered;
        EXPECT_EQ(chunked->status, 411);
    }
    ASSERT_EQ(answered, 1) << "no answer to a chunked upload in 5 tries";
    EXPECT_EQ(server.Client()->Get("/no/such/route")->status, 404);
    EXPECT_EQ(server.Client()->Post("/api/jobs", "\xff\xfe\x00", kJson)->status, 400);
    EXPECT_EQ(server.Client()->Post("/api/jobs", R"({"name":5})", kJson)->status, 400);
    EXPECT_EQ(server.Client()->Post("/api/jobs", R"({"bundle":{"files":"x"}})", kJson)->status,
              400);
    // Still serving.
    EXPECT_EQ(server.Client()->Get("/api/jobs")->status, 200);
}

}  // namespace
}  // namespace rayfarm::api
