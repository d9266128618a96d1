#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "common/util/status.h"
#include "service/farm_status.h"
#include "service/job_store.h"

namespace rayfarm::api {

// The service's HTTP API (docs/api.md, docs/openapi.json): JSON for jobs, blobs and workers,
// the preview and final images, Server-Sent Events and Prometheus metrics, on the JobStore
// (every job operation goes straight to it) and the FarmStatusBoard (live activity, events).
//
// Every byte from the network is hostile: bodies are bounded (413 above the limits, 411 for a
// body without a Content-Length), JSON is checked (400 naming the problem), unknown jobs are
// 404, refused moves 409; event streams and image assemblies are capped (503 when all are
// taken), and no request can crash the service. Text from a request is cut (farm::PeerText)
// before a log line carries it. State changes are POST/PUT only, so a link or an image on
// another site cannot make one. GET /api/health (for probes) needs no token and says nothing
// of any job.
struct HttpApiOptions {
    std::string host = "127.0.0.1";  // a non-loopback host needs a token
    int port = 8080;                 // 0: any free port (tests), read Port() after Start()
    std::string token;               // empty: none; else every request needs it
    size_t maxBlobBytes = size_t(256) << 20;
    size_t maxJsonBytes = size_t(1) << 20;
    int maxEventStreams = 8;     // Server-Sent Event readers at once (each holds a thread)
    int maxImageAssemblies = 2;  // previews and final images assembled at once (a frame each)
    int threads = 16;            // the server's threads, SSE readers included
    // GET /api/health answers 503 once the farm loop has not ticked for this long. It ticks
    // every turn, at least every 50 ms, unless it is stuck or gone; a turn that loads a large
    // scene onto the board can take seconds, so this is long against those (and the probes'
    // failure thresholds add their own patience).
    double loopStaleSeconds = 10;
};

class HttpApi {
public:
    // `onJobsChanged` is called (on an HTTP thread) after every change the API makes to the
    // store, so the service's loop reads it at once; it must not block.
    HttpApi(service::JobStore& store, service::FarmStatusBoard& status, HttpApiOptions options,
            std::function<void()> onJobsChanged);
    ~HttpApi();  // stops
    HttpApi(const HttpApi&) = delete;
    HttpApi& operator=(const HttpApi&) = delete;

    // Binds and serves on its own threads. Errors name host:port: a non-loopback host without
    // a token, a port that cannot be bound.
    Status Start();
    int Port() const;
    // Bounded: returns within a second or two, event-stream readers included.
    void Stop();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace rayfarm::api
