// The HTTP API's pace (api/http_api.h), measured from outside through a real client on
// 127.0.0.1 with keep-alive, as a dashboard or a script would see it:
//   - GET /api/jobs?limit=100 with 5,000 jobs in the store: requests a second;
//   - POST /api/jobs (the scene's blobs already stored, so each is checked, parsed and
//     inserted): jobs a second the service accepts.
// The store is in memory. build/bin/rayfarm-bench-api
// [--jobs N] [--seconds S]. Numbers go to stdout, one line each.
#include <httplib.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iterator>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "api/http_api.h"
#include "api/settings_json.h"
#include "api/stored_settings.h"
#include "service/blob_hash.h"

namespace {

using Clock = std::chrono::steady_clock;
using namespace rayfarm;

std::string ReadFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// `jobs` jobs of one stored scene; the scene's blob hash, or "" when the store fails.
std::string FillStore(service::JobStore& store, int jobs, const render::RenderSettings& settings) {
    // A scene of one file (a bundle with assets is checked the same way, blob by blob).
    const std::string scene =
        ReadFile(std::string(RAYFARM_SOURCE_DIR) + "/scenes/features/soft_shadows.sdl");
    std::string hash = service::BlobHash(scene);
    if (!store.PutBlob(scene).ok()) return {};
    service::NewJob job;
    job.owner = "bench";
    job.settings = api::EncodeStoredSettings(settings);
    job.bundle = {"soft_shadows.sdl", "sdl", {{"soft_shadows.sdl", hash}}};
    job.tileCount = 300;
    for (int i = 0; i < jobs; ++i) {
        job.name = "job " + std::to_string(i);
        if (!store.CreateJob(job).ok()) return {};
    }
    return hash;
}

// GET /api/jobs?limit=100 for `seconds`; false when a request fails.
bool TimeList(httplib::Client& client, int jobs, double seconds) {
    int requests = 0;
    size_t bytes = 0;
    const auto listStart = Clock::now();
    while (std::chrono::duration<double>(Clock::now() - listStart).count() < seconds) {
        httplib::Result r = client.Get("/api/jobs?limit=100&after=2000");
        if (!r || r->status != 200) return std::fprintf(stderr, "list failed\n"), false;
        bytes += r->body.size();
        ++requests;
    }
    const double listSeconds = std::chrono::duration<double>(Clock::now() - listStart).count();
    std::printf("GET /api/jobs?limit=100 with %d jobs: %.0f requests/s (%.2f ms each, %zu bytes)\n",
                jobs, requests / listSeconds, 1000 * listSeconds / requests, bytes / requests);
    return true;
}

// POST /api/jobs of the stored scene for `seconds`; false when a submission fails.
bool TimeSubmit(httplib::Client& client, const render::RenderSettings& settings,
                const std::string& hash, double seconds) {
    const nlohmann::json body = {{"name", "bench"},
                                 {"owner", "bench"},
                                 {"settings", api::SettingsToJson(settings)},
                                 {"bundle",
                                  {{"mainFile", "soft_shadows.sdl"},
                                   {"format", "sdl"},
                                   {"files", {{{"name", "soft_shadows.sdl"}, {"hash", hash}}}}}}};
    const std::string text = body.dump();
    int created = 0;
    const auto submitStart = Clock::now();
    while (std::chrono::duration<double>(Clock::now() - submitStart).count() < seconds) {
        httplib::Result r = client.Post("/api/jobs", text, "application/json");
        if (!r || r->status != 201) return std::fprintf(stderr, "submit failed\n"), false;
        ++created;
    }
    const double submitSeconds = std::chrono::duration<double>(Clock::now() - submitStart).count();
    std::printf(
        "POST /api/jobs (scenes/features/soft_shadows.sdl, blob stored): %.0f jobs/s (%.2f ms "
        "each)\n",
        created / submitSeconds, 1000 * submitSeconds / created);
    return true;
}

int Run(int jobs, double seconds) {
    Expected<service::JobStore> store = service::JobStore::OpenInMemory();
    if (!store.ok()) return std::fprintf(stderr, "%s\n", store.status().message().c_str()), 1;
    const render::RenderSettings settings;
    const std::string hash = FillStore(*store, jobs, settings);
    if (hash.empty()) return 1;
    service::FarmStatusBoard board;
    api::HttpApiOptions options;
    options.port = 0;
    api::HttpApi server(*store, board, options, nullptr);
    if (Status s = server.Start(); !s.ok())
        return std::fprintf(stderr, "%s\n", s.message().c_str()), 1;
    httplib::Client client("127.0.0.1", server.Port());
    client.set_keep_alive(true);
    // httplib sends a request's header and body apart: without this a POST's body would wait
    // for the server's delayed ACK (40 ms), which a browser's or curl's request never does.
    client.set_tcp_nodelay(true);
    const bool timed =
        TimeList(client, jobs, seconds) && TimeSubmit(client, settings, hash, seconds);
    server.Stop();
    return timed ? 0 : 1;
}

int ParseAndRun(int argc, char** argv) {
    CLI::App app{"rayfarm-bench-api: requests a second of the service's HTTP API"};
    int jobs = 5000;
    double seconds = 3;
    app.add_option("--jobs", jobs, "jobs in the store before the list is timed")
        ->capture_default_str();
    app.add_option("--seconds", seconds, "seconds each measurement runs")->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    return Run(jobs, seconds);
}

}  // namespace

// Exceptions (the store, the HTTP client, a failed allocation): caught here, with the reason.
int main(int argc, char** argv) {
    try {
        return ParseAndRun(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rayfarm-bench-api: %s\n", e.what());
        return 1;
    }
}
