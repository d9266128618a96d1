#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "api/stored_settings.h"
#include "api/test_server.h"
#include "common/farm/convert.h"
#include "common/render/tile_renderer.h"
#include "common/scene/file_source.h"
#include "common/scene/load_world.h"
#include "proto/rayfarm.pb.h"
#include "service/blob_hash.h"

namespace rayfarm::api::test {
namespace {

std::string ReadSourceFile(const std::string& relative) {
    std::ifstream in(std::string(RAYFARM_SOURCE_DIR) + "/" + relative, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

const std::map<std::string, std::string>& SceneFiles() {
    static const std::map<std::string, std::string> files{
        {kMainFile, ReadSourceFile("tests/data/farm/features.sdl")},
        {"checker.png", ReadSourceFile("tests/data/farm/checker.png")}};
    return files;
}

render::RenderSettings SmallSettings() {
    render::RenderSettings s;
    s.width = 40;
    s.height = 30;
    s.samplesPerAxis = 1;
    s.maxDepth = 3;
    s.lightSamples = 1;
    s.tileSize = 16;
    return s;
}

nlohmann::json SubmissionBody(const std::string& name, int64_t priority) {
    nlohmann::json files = nlohmann::json::array();
    for (const auto& [file, bytes] : SceneFiles()) {
        files.push_back({{"name", file}, {"hash", service::BlobHash(bytes)}});
    }
    const render::RenderSettings s = SmallSettings();
    return {{"name", name},
            {"owner", "tester"},
            {"priority", priority},
            {"settings",
             {{"width", s.width},
              {"height", s.height},
              {"spp", s.samplesPerAxis},
              {"max-depth", s.maxDepth},
              {"light-samples", s.lightSamples},
              {"tile", s.tileSize}}},
            {"bundle", {{"mainFile", kMainFile}, {"format", "sdl"}, {"files", files}}}};
}

TestServer::TestServer(HttpApiOptions options) : token_(options.token) {
    Expected<service::JobStore> store = service::JobStore::OpenInMemory();
    if (!store.ok()) throw std::runtime_error(store.status().message());
    store_ = std::make_unique<service::JobStore>(std::move(*store));
    options.host = "127.0.0.1";
    options.port = 0;
    api_ = std::make_unique<HttpApi>(*store_, board_, std::move(options), [this] { ++changes_; });
    Status started = api_->Start();
    if (!started.ok()) throw std::runtime_error(started.message());
}

TestServer::~TestServer() { api_->Stop(); }

std::unique_ptr<httplib::Client> TestServer::Client(const std::string& token) const {
    auto client = std::make_unique<httplib::Client>("127.0.0.1", api_->Port());
    client->set_connection_timeout(5);
    client->set_read_timeout(20);
    if (!token.empty()) client->set_bearer_token_auth(token);
    return client;
}

service::JobId TestServer::Submit(const std::string& name, int64_t priority) {
    auto client = Client(token_);
    for (const auto& [file, bytes] : SceneFiles()) {
        httplib::Result put = client->Put(("/api/blobs/" + service::BlobHash(bytes)).c_str(), bytes,
                                          "application/octet-stream");
        EXPECT_TRUE(put && (put->status == 201 || put->status == 200));
    }
    httplib::Result created =
        client->Post("/api/jobs", SubmissionBody(name, priority).dump(), "application/json");
    EXPECT_TRUE(created && created->status == 201) << (created ? created->body : "no answer");
    if (!created || created->status != 201) return 0;
    return nlohmann::json::parse(created->body).at("id").get<service::JobId>();
}

void TestServer::RecordAllTiles(service::JobId id, bool finish, int onlyFirst) {
    scene::MemoryFileSource files(SceneFiles());
    Expected<scene::LoadedWorld> world =
        scene::LoadWorld(kMainFile, scene::SceneFormat::kSdl, files);
    ASSERT_TRUE(world.ok()) << world.status().message();
    Expected<std::optional<service::Job>> job = store_->GetJob(id);
    ASSERT_TRUE(job.ok() && job->has_value());
    Expected<render::RenderSettings> settings = DecodeStoredSettings((*job)->settings);
    ASSERT_TRUE(settings.ok());
    ASSERT_TRUE(store_->SetState(id, service::JobState::kRunning, "first tile dealt").ok());
    render::TileRenderer renderer(world->world, *settings);
    const int tiles = renderer.layout().tileCount();
    for (int tile = 0; tile < (onlyFirst < 0 ? tiles : onlyFirst); ++tile) {
        proto::TileResult wire;
        farm::ToProto(renderer.Render(tile), farm::TileKey{1, tile, 0}, &wire);
        Expected<service::Outcome> recorded =
            store_->RecordTile(id, tile, wire.SerializeAsString(), "test-worker");
        ASSERT_TRUE(recorded.ok() && *recorded == service::Outcome::kApplied);
    }
    if (finish) {
        ASSERT_TRUE(store_->SetState(id, service::JobState::kDone, "every tile recorded").ok());
    }
}

nlohmann::json BodyJson(const httplib::Result& result) {
    if (!result) return nlohmann::json();
    return nlohmann::json::parse(result->body, nullptr, false);
}

}  // namespace rayfarm::api::test
