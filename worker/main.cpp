// rayfarm-worker: renders tiles for a rayfarm coordinator.
//   rayfarm-worker --connect tcp://HOST:PORT [--threads T] [--once] [--log-level L]
#include <csignal>
#include <cstdio>
#include <exception>
#include <thread>

// GCC 12 reports a false -Wnull-dereference inside CLI11's string splitting (inlined into
// this file); the header is not ours to fix.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <CLI/CLI.hpp>
#pragma GCC diagnostic pop

#include "common/util/log.h"
#include "worker/worker.h"

namespace {

extern "C" void OnStopSignal(int) { rayfarm::worker::RequestStop(); }

void InstallSignalHandlers() {
    struct sigaction action {};
    action.sa_handler = OnStopSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0;  // no SA_RESTART: let poll return so the loop sees the request
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
    rayfarm::worker::WorkerOptions options;
    options.threads = int(std::max(1u, std::thread::hardware_concurrency()));
    std::string logLevel = "info";

    CLI::App app{"rayfarm-worker: renders tiles for a rayfarm coordinator"};
    app.add_option("--connect", options.connect,
                   "coordinator endpoint, e.g. tcp://render-host:5555")
        ->required();
    app.add_option("--threads", options.threads, "render threads (default: all cores)")
        ->check(CLI::Range(1, 1024));
    app.add_flag("--once", options.once, "exit after one render instead of waiting for more");
    app.add_option("--log-level", logLevel, "trace, debug, info, warn or error")
        ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
    app.add_option("--cache", options.bundleCacheSize, "scene bundles kept across renders")
        ->check(CLI::Range(1, 1000));
    // Hidden test hooks (empty group): fake another protocol version or math variant; slow
    // every tile down; fail every tile.
    app.add_option("--test-protocol-version", options.protocolVersion)->group("");
    app.add_option("--test-math-variant", options.mathVariant)->group("");
    app.add_option("--test-tile-delay-ms", options.tileDelayMs)->group("");
    app.add_flag("--test-fail-every-tile", options.failEveryTile)->group("");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        int code = app.exit(e);
        return code == 0 ? 0 : rayfarm::worker::kExitUsage;
    }

    rayfarm::util::InitLogging(logLevel.c_str());
    InstallSignalHandlers();
    try {
        return rayfarm::worker::RunWorker(options);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rayfarm-worker: %s\n", e.what());
        return 1;
    }
}
