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

// The command line: the worker's options, its log level and its CURVE flags.
struct CommandLine {
    rayfarm::worker::WorkerOptions options;
    std::string logLevel = "info";
    std::string keyFile;
    std::string coordinatorKeyFile;
    bool insecure = false;
};

void AddFlags(CLI::App& app, CommandLine& line) {
    rayfarm::worker::WorkerOptions& options = line.options;
    app.add_option("--connect", options.connect,
                   "coordinator endpoint, e.g. tcp://render-host:5555")
        ->required();
    app.add_option("--threads", options.threads, "render threads (default: all cores)")
        ->check(CLI::Range(1, 1024));
    app.add_option("--key", line.keyFile,
                   "this worker's CURVE secret key (rayfarm keygen -o NAME)");
    app.add_option("--coordinator-key", line.coordinatorKeyFile,
                   "the coordinator's public key (coordinator.pub): talk to no other");
    app.add_flag("--insecure", line.insecure,
                 "allow a tcp:// coordinator without keys (no encryption, no authentication)");
    app.add_flag("--once", options.once, "exit after one render instead of waiting for more");
    app.add_option("--log-level", line.logLevel, "trace, debug, info, warn or error")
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
}

// Reads the keys the CURVE flags name into options.curve; the first problem with the flags
// or the key files, or ok.
rayfarm::Status SetUpCurve(CommandLine& line) {
    if (const std::string problem = CheckCurveFlags(line.options.connect, line.keyFile,
                                                    line.coordinatorKeyFile, line.insecure);
        !problem.empty()) {
        return rayfarm::Status::Error(problem);
    }
    if (line.keyFile.empty()) {
        if (line.options.connect.rfind("ipc://", 0) != 0) {
            spdlog::warn(
                "worker: --insecure: the connection to {} is neither encrypted nor "
                "authenticated",
                line.options.connect);
        }
        return rayfarm::Status::Ok();
    }
    rayfarm::Expected<rayfarm::net::CurveKeyPair> own =
        rayfarm::net::ReadSecretKeyFile(line.keyFile);
    rayfarm::Expected<rayfarm::net::CurveKey> coordinator =
        rayfarm::net::ReadPublicKeyFile(line.coordinatorKeyFile);
    for (const rayfarm::Status& status : {own.status(), coordinator.status()}) {
        if (!status.ok()) return status;
    }
    line.options.curve = rayfarm::worker::WorkerCurve{*own, *coordinator};
    return rayfarm::Status::Ok();
}

// Parses the flags, sets up logging and the keys, and runs the worker; its exit code.
int Main(int argc, char** argv) {
    CommandLine line;
    line.options.threads = int(std::max(1u, std::thread::hardware_concurrency()));
    CLI::App app{"rayfarm-worker: renders tiles for a rayfarm coordinator"};
    AddFlags(app, line);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        int code = app.exit(e);
        return code == 0 ? 0 : rayfarm::worker::kExitUsage;
    }

    rayfarm::util::InitLogging(line.logLevel.c_str());
    if (const rayfarm::Status curve = SetUpCurve(line); !curve.ok()) {
        std::fprintf(stderr, "rayfarm-worker: error: %s\n", curve.message().c_str());
        return rayfarm::worker::kExitUsage;
    }
    InstallSignalHandlers();
    return rayfarm::worker::RunWorker(line.options);
}

}  // namespace

// Exceptions are for start-up (a flag CLI11 refuses to register, a socket that cannot be
// made): caught here, once, with the reason.
int main(int argc, char** argv) {
    try {
        return Main(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rayfarm-worker: %s\n", e.what());
        return 1;
    }
}
