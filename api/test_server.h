#pragma once

// A real HttpApi on 127.0.0.1 (any free port) over an in-memory JobStore, a real status board
// and a real cpp-httplib client: what the API tests talk to. Also the test scene as a bundle
// (tests/data/farm/features.sdl and its texture) and the tiles of a job rendered here, the
// way a worker renders them.

#include <httplib.h>

#include <atomic>
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "api/http_api.h"
#include "common/render/settings.h"
#include "service/farm_status.h"
#include "service/job_store.h"

namespace rayfarm::api::test {

// The scene's files by bundle name, read from the source tree.
const std::map<std::string, std::string>& SceneFiles();
inline constexpr const char* kMainFile = "features.sdl";
// Small settings of the scene: 40x30, 1 sample, tiles of 16 (6 tiles).
render::RenderSettings SmallSettings();

// The body of POST /api/jobs for the scene at SmallSettings().
nlohmann::json SubmissionBody(const std::string& name = "test job", int64_t priority = 0);

class TestServer {
public:
    explicit TestServer(HttpApiOptions options = {});
    ~TestServer();

    service::JobStore& store() { return *store_; }
    service::FarmStatusBoard& board() { return board_; }
    HttpApi& api() { return *api_; }
    int changes() const { return changes_.load(); }
    // A client of the server; `token` is sent as a bearer token when not empty.
    std::unique_ptr<httplib::Client> Client(const std::string& token = "") const;

    // Uploads the scene's blobs and creates a job (through the API); its id.
    service::JobId Submit(const std::string& name = "test job", int64_t priority = 0);
    // Renders every tile of job `id` (of SmallSettings) here and records it, as the service's
    // loop would; then marks the job done when `finish`.
    void RecordAllTiles(service::JobId id, bool finish, int onlyFirst = -1);

private:
    std::unique_ptr<service::JobStore> store_;
    service::FarmStatusBoard board_;
    std::unique_ptr<HttpApi> api_;
    std::atomic<int> changes_{0};
    std::string token_;
};

// The bytes of `path` as a JSON object (an error's body, a job).
nlohmann::json BodyJson(const httplib::Result& result);

}  // namespace rayfarm::api::test
