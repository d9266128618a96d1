// rayfarm-worker: renders tiles for a rayfarm coordinator.
//   rayfarm-worker --connect tcp://HOST:PORT --key NAME.key --coordinator-key coordinator.pub
//                  [--threads T] [--once] [--log-level L]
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

#include "common/net/curve_key_files.h"
#include "common/settings/setting_table.h"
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

// The worker's half of fail-closed: keys for any network endpoint unless --insecure, both keys
// or neither. Empty when the flags are consistent, else what to do.
std::string CheckCurveFlags(const std::string& endpoint, const std::string& keyFile,
                            const std::string& coordinatorKeyFile, bool insecure) {
    if (keyFile.empty() != coordinatorKeyFile.empty()) {
        return "--key and --coordinator-key go together: this worker's secret key and the "
               "coordinator's public key";
    }
    const bool network = endpoint.rfind("ipc://", 0) != 0;
    if (keyFile.empty() && network && !insecure) {
        return "connecting to " + endpoint +
               " without keys would take work from whoever answers there; make a key with "
               "`rayfarm keygen -o NAME`, give NAME.pub to the coordinator's "
               "--authorized-workers directory, and start with --key NAME.key "
               "--coordinator-key coordinator.pub (or say --insecure on a network you trust)";
    }
    return "";
}

}  // namespace

int main(int argc, char** argv) {
    rayfarm::worker::WorkerOptions options;
    options.threads = int(std::max(1u, std::thread::hardware_concurrency()));
    std::string logLevel = "info";
    std::string keyFile, coordinatorKeyFile;
    bool insecure = false;

    CLI::App app{"rayfarm-worker: renders tiles for a rayfarm coordinator"};
    app.add_option("--connect", options.connect,
                   "coordinator endpoint, e.g. tcp://render-host:5555")
        ->required();
    app.add_option("--threads", options.threads, "render threads (default: all cores)")
        ->check(CLI::Range(1, 1024));
    app.add_option("--key", keyFile, "this worker's CURVE secret key (rayfarm keygen -o NAME)");
    app.add_option("--coordinator-key", coordinatorKeyFile,
                   "the coordinator's public key (coordinator.pub): talk to no other");
    app.add_flag("--insecure", insecure,
                 "allow a tcp:// coordinator without keys (no encryption, no authentication)");
    app.add_flag("--once", options.once, "exit after one render instead of waiting for more");
    app.add_option("--log-level", logLevel, "trace, debug, info, warn or error")
        ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
    app.add_option("--cache", options.bundleCacheSize, "scene bundles kept across renders")
        ->check(CLI::Range(1, 1000));
    // This worker's own limits: jobs beyond them are refused, whatever the coordinator asks
    // (the sample, light and depth caps can only be lowered: the wire admits no more).
    app.add_option("--max-tile-memory", options.limits.maxTileBytes,
                   "memory one tile may take, e.g. 512MiB or 2GiB (default: a quarter of this "
                   "machine's memory, divided among the threads)")
        ->transform(CLI::AsSizeValue(false));
    app.add_option("--max-spp", options.limits.maxSamplesPerAxis,
                   "largest N of the NxN samples per pixel a job may ask for")
        ->capture_default_str()
        ->check(CLI::Range(1, rayfarm::settings::kSamplesPerAxis.max));
    app.add_option("--max-light-samples", options.limits.maxLightSamples,
                   "most shadow rays per light per sample a job may ask for")
        ->capture_default_str()
        ->check(CLI::Range(1, rayfarm::settings::kLightSamples.max));
    app.add_option("--max-depth", options.limits.maxDepth, "longest ray tree a job may ask for")
        ->capture_default_str()
        ->check(CLI::Range(0, rayfarm::settings::kMaxDepth.max));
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
    if (const std::string problem =
            CheckCurveFlags(options.connect, keyFile, coordinatorKeyFile, insecure);
        !problem.empty()) {
        std::fprintf(stderr, "rayfarm-worker: error: %s\n", problem.c_str());
        return rayfarm::worker::kExitUsage;
    }
    if (!keyFile.empty()) {
        rayfarm::Expected<rayfarm::net::CurveKeyPair> own =
            rayfarm::net::ReadSecretKeyFile(keyFile);
        rayfarm::Expected<rayfarm::net::CurveKey> coordinator =
            rayfarm::net::ReadPublicKeyFile(coordinatorKeyFile);
        for (const rayfarm::Status& status : {own.status(), coordinator.status()}) {
            if (status.ok()) continue;
            std::fprintf(stderr, "rayfarm-worker: error: %s\n", status.message().c_str());
            return rayfarm::worker::kExitUsage;
        }
        options.curve = rayfarm::worker::WorkerCurve{*own, *coordinator};
    } else if (options.connect.rfind("ipc://", 0) != 0) {
        spdlog::warn(
            "worker: --insecure: the connection to {} is neither encrypted nor "
            "authenticated",
            options.connect);
    }
    InstallSignalHandlers();
    try {
        return rayfarm::worker::RunWorker(options);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rayfarm-worker: %s\n", e.what());
        return 1;
    }
}
