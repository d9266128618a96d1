#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "api/http_api.h"
#include "cli/commands.h"
#include "cli/curve_key_flags.h"
#include "cli/exit_codes.h"
#include "cli/listen_endpoint.h"
#include "common/util/log.h"
#include "common/util/wakeup.h"
#include "coordinator/farm_service.h"
#include "service/farm_status.h"
#include "service/job_store.h"

namespace rayfarm::cli {
namespace {

struct ServeFlags {
    std::string state;
    std::string listen;
    CurveKeyFlags curve;
    int workers = 0;
    int workerThreads = 1;
    int maxActiveJobs = coordinator::ServeOptions{}.maxActiveJobs;
    std::string http = "127.0.0.1:8080";
    std::string httpTokenFile;
    int testWorkerDelayMs = 0;  // tests: makes local workers slow enough to be interrupted
};

// "HOST:PORT" (PORT 0: any free one) into the API's options; false when it is not that.
bool ParseHttpAddress(const std::string& address, api::HttpApiOptions* options) {
    const size_t colon = address.rfind(':');
    if (colon == std::string::npos || colon == 0) return false;
    try {
        size_t used = 0;
        const int port = std::stoi(address.substr(colon + 1), &used);
        if (used != address.size() - colon - 1 || port < 0 || port > 65535) return false;
        options->host = address.substr(0, colon);
        options->port = port;
        return true;
    } catch (const std::exception&) {
        return false;
    }
}

// The token: the file's first line, which must be there and long enough not to be guessed.
Expected<std::string> ReadToken(const std::string& path) {
    std::ifstream in(path);
    if (!in) return Status::Error(path + ": cannot read the HTTP token file");
    std::string token;
    std::getline(in, token);
    while (!token.empty() && (token.back() == '\r' || token.back() == ' ')) token.pop_back();
    if (token.size() < 16) {
        return Status::Error(path + ": the HTTP token must be at least 16 characters (e.g. " +
                             "head -c 24 /dev/urandom | base64 > " + path + ")");
    }
    return token;
}

int RunServe(const ServeFlags& flags) {
    if (flags.listen.empty() && flags.workers == 0) {
        return Fail(
            "serve needs workers: --listen ENDPOINT for remote ones, --workers N for "
            "local ones, or both",
            kExitUsage);
    }
    if (!flags.listen.empty()) {
        if (Status s = CheckListenEndpoint(flags.listen); !s.ok()) return Fail(s, kExitUsage);
    }
    api::HttpApiOptions http;
    if (!ParseHttpAddress(flags.http, &http)) {
        return Fail("--http " + flags.http + ": expected HOST:PORT, e.g. 127.0.0.1:8080",
                    kExitUsage);
    }
    if (!flags.httpTokenFile.empty()) {
        Expected<std::string> token = ReadToken(flags.httpTokenFile);
        if (!token.ok()) return Fail(token.status(), kExitInput);
        http.token = *token;
    }
    Expected<service::JobStore> store = service::JobStore::Open(flags.state);
    if (!store.ok()) return Fail(store.status(), kExitInput);
    spdlog::info("serve: state in {} (schema {})", store->path(),
                 service::JobStore::SchemaVersion());
    service::FarmStatusBoard status;
    Expected<util::Wakeup> jobsChanged = util::Wakeup::Create();
    if (!jobsChanged.ok()) return Fail(jobsChanged.status(), kExitFarm);
    api::HttpApi server(*store, status, http, [&jobsChanged] { jobsChanged->Raise(); });
    if (Status started = server.Start(); !started.ok()) return Fail(started, kExitUsage);
    // On stderr at every log level: scripts and tests read the port chosen for :0 here.
    std::fprintf(stderr, "rayfarm serve: HTTP API and dashboard on http://%s:%d/\n",
                 http.host.c_str(), server.Port());

    coordinator::FarmOptions options;
    options.localWorkers = flags.workers;
    options.threadsPerWorker = flags.workerThreads;
    options.listen = flags.listen;
    flags.curve.ApplyTo(options);
    options.progressBar = false;
    if (flags.testWorkerDelayMs > 0) {
        options.localWorkerArgs.push_back("--test-tile-delay-ms=" +
                                          std::to_string(flags.testWorkerDelayMs));
    }
    coordinator::ServeOptions serve;
    serve.maxActiveJobs = flags.maxActiveJobs;

    const Status served =
        coordinator::ServeFarm(*store, status, options, serve, &*jobsChanged, nullptr);
    status.Close();  // wakes the event streams, so the server stops at once
    server.Stop();
    return served.ok() ? 0 : Fail(served, kExitFarm);
}

}  // namespace

void RegisterServeCommand(CLI::App& app, int& exitCode) {
    auto flags = std::make_shared<ServeFlags>();
    CLI::App* cmd = app.add_subcommand(
        "serve",
        "Run the farm as a long-lived service: a queue of jobs kept in --state (SQLite) that "
        "survives restarts, and workers that stay connected across jobs. Stops on SIGINT or "
        "SIGTERM; started again on the same --state, every job continues where it was");
    cmd->add_option("--state", flags->state,
                    "the service's directory: its database of jobs, bundles and accepted tiles "
                    "(created, mode 0700)")
        ->required();
    cmd->add_option("--listen", flags->listen,
                    "accept remote workers on this endpoint, e.g. tcp://*:5555");
    AddCurveKeyFlags(*cmd, flags->curve, "");
    cmd->add_option("--workers", flags->workers, "also run this many local rayfarm-workers")
        ->check(CLI::Range(0, 256));
    cmd->add_option("--worker-threads", flags->workerThreads, "threads per local worker")
        ->capture_default_str()
        ->check(CLI::Range(1, 1024));
    cmd->add_option("--max-active-jobs", flags->maxActiveJobs,
                    "jobs loaded on the board at once (each holds its image in memory); the "
                    "rest wait in the queue")
        ->capture_default_str()
        ->check(CLI::Range(1, 1024));
    cmd->add_option("--http", flags->http,
                    "HOST:PORT of the HTTP API and the dashboard (port 0: any free one); a "
                    "host other than loopback needs --http-token")
        ->capture_default_str();
    cmd->add_option("--http-token", flags->httpTokenFile,
                    "a file whose first line is the token every HTTP request must carry "
                    "(Authorization: Bearer TOKEN; the dashboard asks for it once)");
    cmd->add_option("--test-worker-delay-ms", flags->testWorkerDelayMs)->group("");
    cmd->callback([flags, &exitCode] { exitCode = RunServe(*flags); });
}

}  // namespace rayfarm::cli
