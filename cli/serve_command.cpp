#include <atomic>
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/listen_endpoint.h"
#include "common/util/log.h"
#include "coordinator/farm_service.h"
#include "service/farm_status.h"
#include "service/job_store.h"

namespace rayfarm::cli {
namespace {

struct ServeFlags {
    std::string state;
    std::string listen;
    std::string key;
    std::string authorizedWorkers;
    bool insecure = false;
    int workers = 0;
    int workerThreads = 1;
    int maxActiveJobs = coordinator::ServeOptions{}.maxActiveJobs;
};

int RunServe(const ServeFlags& flags) {
    if (flags.listen.empty() && flags.workers == 0) {
        std::fprintf(stderr,
                     "rayfarm: error: serve needs workers: --listen ENDPOINT for remote ones, "
                     "--workers N for local ones, or both\n");
        return kExitUsage;
    }
    if (!flags.listen.empty()) {
        if (Status s = CheckListenEndpoint(flags.listen); !s.ok()) {
            std::fprintf(stderr, "rayfarm: error: %s\n", s.message().c_str());
            return kExitUsage;
        }
    }
    Expected<service::JobStore> store = service::JobStore::Open(flags.state);
    if (!store.ok()) {
        std::fprintf(stderr, "rayfarm: error: %s\n", store.status().message().c_str());
        return kExitInput;
    }
    spdlog::info("serve: state in {} (schema {})", store->path(),
                 service::JobStore::SchemaVersion());
    service::FarmStatusBoard status;
    std::atomic<bool> jobsChanged{false};

    coordinator::FarmOptions options;
    options.localWorkers = flags.workers;
    options.threadsPerWorker = flags.workerThreads;
    options.listen = flags.listen;
    options.keyFile = flags.key;
    options.authorizedWorkersDir = flags.authorizedWorkers;
    options.insecure = flags.insecure;
    options.progressBar = false;
    coordinator::ServeOptions serve;
    serve.maxActiveJobs = flags.maxActiveJobs;

    const Status served =
        coordinator::ServeFarm(*store, status, options, serve, &jobsChanged, nullptr);
    status.Close();
    if (!served.ok()) {
        std::fprintf(stderr, "rayfarm: error: %s\n", served.message().c_str());
        return kExitFarm;
    }
    return 0;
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
    cmd->add_option("--key", flags->key,
                    "the coordinator's CURVE secret key (rayfarm keygen -o coordinator)");
    cmd->add_option("--authorized-workers", flags->authorizedWorkers,
                    "with --key: a directory of the admitted workers' NAME.pub files");
    cmd->add_flag("--insecure", flags->insecure,
                  "allow --listen on a network endpoint without --key (anyone who reaches it "
                  "gets every job's scene and can send tiles)");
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
    cmd->callback([flags, &exitCode] { exitCode = RunServe(*flags); });
}

}  // namespace rayfarm::cli
