#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "common/farm/protocol.h"
#include "common/net/curve_key.h"
#include "worker/job_limits.h"

namespace rayfarm::worker {

// CURVE on the worker's connection: its own key pair (NAME.key) and the public key of the one
// coordinator it will talk to; with any other the handshake fails and nothing passes.
struct WorkerCurve {
    net::CurveKeyPair own;
    net::CurveKey coordinator;
};

// How rayfarm-worker behaves; main.cpp fills it from the command line.
struct WorkerOptions {
    std::string connect;               // coordinator endpoint, e.g. tcp://host:5555
    std::optional<WorkerCurve> curve;  // none: plain (ipc://, or tcp:// with --insecure)
    int threads = 1;                   // render threads, one TileRenderer each
    // Exit after the first render instead of waiting for more: on its Release, or once the
    // coordinator that welcomed us has been silent for its liveness window (it died, or the
    // Release was lost). Before a first Welcome it waits, as a batch job's workers must.
    bool once = false;
    // Timing until a coordinator's Welcome replaces it with its own.
    double heartbeatSeconds = 1;
    double deadAfterSeconds = 5;  // coordinator silent this long: reconnect
    double initialBackoffSeconds = 0.25;
    double maxBackoffSeconds = 16;
    size_t bundleCacheSize = 4;  // scene bundles kept by hash across renders
    // Jobs beyond these are refused with a TileFailed; a zero maxTileBytes means
    // DefaultMaxTileBytes(threads).
    JobLimits limits;
    // Test hooks (hidden flags): speak another protocol version, or claim another math
    // variant (farm::MathVariant) in the hello; sleep after every tile so a fault can be
    // injected while a render is surely under way (a huge delay makes a straggler that still
    // heartbeats; a CancelTile or a stop ends the sleep); fail every tile.
    uint32_t protocolVersion = farm::kProtocolVersion;
    std::string mathVariant;  // empty: this machine's (farm::MathVariant)
    int tileDelayMs = 0;
    bool failEveryTile = false;  // report every tile as failed (a broken machine)
};

// Process exit codes of rayfarm-worker.
inline constexpr int kExitOk = 0;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitRefused = 3;  // the coordinator refused us (e.g. protocol version)
// --once: the coordinator that welcomed us went silent for its liveness window, unreleased.
inline constexpr int kExitCoordinatorLost = 4;

// Serves coordinators until RequestStop (then says Goodbye, giving its tiles back), a
// Release when `once` is set (or then its coordinator's silence), or a refusal. Reconnects
// with capped back-off while the coordinator is absent or silent. Returns the exit code.
int RunWorker(const WorkerOptions& options);

// Asks RunWorker to stop soon. Async-signal-safe: SIGINT/SIGTERM handlers call it.
void RequestStop();

}  // namespace rayfarm::worker
