#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "common/farm/bundle.h"
#include "common/image/image.h"
#include "common/render/settings.h"
#include "common/render/tile.h"
#include "common/util/status.h"

namespace rayfarm::coordinator {

struct WorkerStats {
    std::string id;    // "w3": the name the coordinator's log lines use
    std::string host;  // the worker's host name
    int pid = 0;
    int threads = 0;
    bool local = false;  // started by this coordinator
    int tiles = 0;       // tiles accepted into the image
    render::RayCounts rays;
    double busySeconds = 0;     // sum of its tiles' render times (thread seconds)
    double tilesPerSecond = 0;  // accepted tiles over the time it was connected
    // What its time went to besides tracing (worker_costs.h); -1 where too few results tell.
    double joinSeconds = -1;             // hello to first result, less that tile's rendering
    double overheadSecondsPerTile = -1;  // thread seconds a tile, after the first
    std::string state;                   // "working", "finished", "dead", "left", "banned"
};

// What the progress bar shows; also handed to FarmOptions::onProgress.
struct FarmProgress {
    int tilesDone = 0;
    int tileCount = 0;
    int workersAlive = 0;
    double elapsedSeconds = 0;
    std::vector<WorkerStats> workers;  // connected workers
};

struct FarmOptions {
    int localWorkers = 0;  // rayfarm-worker processes to start on this machine
    int threadsPerWorker = 1;
    std::string listen;  // extra endpoint for remote workers, e.g. tcp://*:5555;
                         // empty = none (local workers use a private ipc://)
    // CURVE (common/net/curve_sockets.h): with keyFile (the coordinator's NAME.key) every
    // endpoint is encrypted and only workers whose NAME.pub is in authorizedWorkersDir (read
    // again at each connection) are admitted, known from then on as "NAME/wN". Both or
    // neither. Without them a --listen endpoint other than ipc:// is refused unless
    // `insecure` is set. Local workers get a throw-away key of the coordinator's.
    std::string keyFile;
    std::string authorizedWorkersDir;
    bool insecure = false;
    // With keyFile: how often the allow-list is read again for the workers already
    // connected (and at once on SIGHUP); a worker whose key file is gone is revoked, its
    // tiles go back to the queue and nothing more it sends is read.
    double allowListCheckSeconds = 2.0;
    std::string workerBinary;  // path of rayfarm-worker; default: beside the running
                               // executable
    // No usable worker for this long (at start, or all dead): fail. Long enough for remote
    // workers to be started by hand or by a cluster's scheduler after the render begins.
    double workerTimeoutSeconds = 30;
    // A message each way at least this often when there is nothing else to say: a second costs
    // nothing on the wire and lets a dead peer be noticed within a few seconds.
    double heartbeatSeconds = 1;
    // A worker silent this long is dead and its tiles requeued: five missed heartbeats, so one
    // slow moment (a swapping machine, a lost packet) is not taken for a death.
    double deadAfterSeconds = 5;
    // Failures of one tile, and of one worker, tolerated: a tile that fails on three workers
    // is broken, not unlucky, and a worker that fails three tiles is blocked.
    int maxTileAttempts = 3;
    // Jobs a worker keeps in flight per render thread: one rendering, the rest queued so no
    // thread waits for a round trip. A worker that finishes faster returns its credits sooner
    // and so takes more tiles.
    int creditsPerWorker = 2;
    // Deal no tile before this many workers have joined (or workerTimeoutSeconds passed), so
    // that a short render is really shared: for benchmarks and tests. 0 = start at once.
    int waitForWorkers = 0;

    // Stragglers: a worker that heartbeats but hangs or crawls on a tile would hold the end of
    // the render. Speculative re-execution, as MapReduce's backup tasks (Dean & Ghemawat,
    // OSDI 2004, section 3.6): once no tile is left to deal, a worker with free credit gets a
    // second copy of the oldest tile in flight on another worker, if that copy has been out
    // longer than max(speculateAfterSeconds, speculateMedianMultiple x the median
    // deal-to-result time of the tiles finished so far). At most two copies of a tile are in
    // flight at once. The first result wins; the other copy's worker is told to cancel (a late
    // result is dropped by the (render, tile, attempt) fencing). Which copy wins never changes
    // the image: a tile's bytes are a function of scene, settings and tile index only.
    bool speculate = true;
    double speculateAfterSeconds = 2;  // floor: fast renders never duplicate a tile
    double speculateMedianMultiple = 3;
    // A copy in flight this long is given up even though its worker heartbeats: counted as a
    // failure of the tile and of the worker (maxTileAttempts applies), its worker told to
    // cancel, and the tile requeued unless its other copy still runs. 0 = the default
    // deadline, relative to the farm's own pace (tile_book.h, kDefaultDeadlineMedianMultiple):
    // a peer that takes tiles and never answers loses them, while a legitimately heavy tile
    // (many samples, big tiles), which can take minutes, still finishes.
    double tileTimeoutSeconds = 0;

    // The journal of accepted tiles that lets a killed render continue (farm_journal.h):
    // empty = none. Without `resume` a journal there is replaced.
    std::string journalPath;
    // Continue from journalPath: its tiles go into the image as they are, the rest is
    // rendered. Errors when the journal is missing, of another scene or settings, or damaged
    // before its tail.
    bool resume = false;

    // Exact verification (verify.h): this fraction of the tiles, chosen from the seed, is
    // rendered a second time on another worker than the one whose result came first (or in
    // the coordinator when no other is left), and the bytes compared. A mismatch is judged by
    // the coordinator's own render of the tile; the worker that lied is blocked and every tile
    // it sent is discarded and rendered again. 0: none, and this process builds no world.
    double verifyFraction = 0;

    std::string previewPath;  // rewritten every few seconds when set (pending grey)
    double previewSeconds = 2;
    bool progressBar = true;  // on stderr: a bar on a tty, plain lines otherwise

    // Optional hooks, called on the calling thread.
    std::function<void(const FarmProgress&)> onProgress;  // a few times a second
    std::function<void(const std::string&)> onListening;  // the resolved --listen endpoint
    std::vector<std::string> localWorkerArgs;             // extra arguments (tests)
};

struct FarmOutput {
    image::Image image;
    render::RayCounts rays;
    double seconds = 0;  // wall clock of the whole farm render, start-up included
    int tiles = 0;
    std::vector<WorkerStats> workers;  // every worker that joined, in joining order
    uint64_t bytesReceived = 0;        // message payload bytes, both directions
    uint64_t bytesSent = 0;
    double bytesPerPixel = 0;  // (received + sent) / pixels
    int bundlesSent = 0;       // 0 when every worker had the scene cached
    int tilesRequeued = 0;     // tiles given to another worker after a death/failure
    int tileFailures = 0;
    int backupCopies = 0;     // speculative second copies dealt (FarmOptions::speculate)
    int backupWins = 0;       // tiles whose backup copy finished first
    int tilesTimedOut = 0;    // copies given up at FarmOptions::tileTimeoutSeconds
    int resultsRejected = 0;  // forged or broken results; each blocked its worker
    int tilesReused = 0;      // tiles taken from the journal (FarmOptions::resume)
    // FarmOptions::verifyFraction: tiles whose second opinion came, second opinions that
    // differed, tiles the coordinator rendered itself, liars' results discarded and rendered
    // again, and the names of the liars (each blocked).
    int tilesChecked = 0;
    int verifyMismatches = 0;
    int ownRenders = 0;
    int tilesDiscarded = 0;
    std::vector<std::string> liars;
    double busySeconds = 0;  // sum over workers: rendering thread-seconds
    // The farm's costs beyond tracing (worker_costs.h), over the workers that tell them: the
    // median time to join, and the thread seconds per tile, weighted by their tiles; -1 if none.
    double joinSeconds = -1;
    double overheadSecondsPerTile = -1;
    std::vector<std::string> warnings;  // e.g. a worker of another build
};

// Renders the frame on a farm: starts `localWorkers` rayfarm-worker processes on a private
// endpoint, listens on `listen` for remote ones, deals tiles out with credit-based flow
// control and assembles them with the same Assembler as a local render, so the image is
// bit-identical to RenderLocal for any tile size and worker count.
// Errors (the coordinator-started workers are stopped first in every case): no usable worker
// within workerTimeoutSeconds (naming refused workers and local workers that exited); a
// worker that cannot load the scene bundle (its message); a tile that failed maxTileAttempts
// times; an endpoint that cannot be bound; a missing worker binary; a journal that cannot be
// written or resumed from; SIGINT or SIGTERM (StopSignals::Received() then names the signal;
// the journal is synced and kept for --resume); --listen on a network without keys or
// --insecure (the message says how to make keys); a key file or allow-list directory that
// cannot be read.
Expected<FarmOutput> RenderOnFarm(const farm::SceneBundle& bundle,
                                  const render::RenderSettings& settings,
                                  const FarmOptions& options);

}  // namespace rayfarm::coordinator
