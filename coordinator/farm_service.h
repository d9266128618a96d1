#pragma once

#include <atomic>
#include <cstdint>

#include "common/util/status.h"
#include "common/util/wakeup.h"
#include "coordinator/farm.h"
#include "service/farm_status.h"
#include "service/job_store.h"

namespace rayfarm::coordinator {

// How the service runs its store's jobs.
struct ServeOptions {
    // Jobs on the board at once (loaded: bundle parsed, image in memory), highest priority
    // first; the rest wait in the store. Each holds a float image of its frame, so this bounds
    // the service's memory however many jobs are queued; it is more than enough to keep any
    // farm busy, since one job already feeds every worker.
    int maxActiveJobs = 8;
    // The largest message a worker may send (ZMQ_MAXMSGSIZE on the socket, set before any
    // connection): one tile's result. A job whose tiles need more fails at once with a message
    // saying so, instead of raising the bound for every peer: a peer that announces a huge frame
    // and stalls could otherwise make the service hold that much. 64 MiB fits tiles of 1024 px.
    int64_t maxWorkerMessageBytes = int64_t(64) << 20;
    // The store is read for new jobs and changes this often, and at once when jobsChanged
    // is raised (the HTTP API raises it after each change it makes)...
    double readStoreSeconds = 0.25;
    // ...but not sooner than this after the last read, however fast changes come: a read walks
    // every runnable job, so a flood of submissions is read in batches (a read for every
    // change cost jobs/s accepted: bench/NOTES.md, "The service"), while the first change
    // after a quiet spell is read at once.
    double minSecondsBetweenReads = 0.02;
    // The FarmStatus is published this often.
    double statusSeconds = 0.25;
};

// A long-lived coordinator over `store`'s jobs (`rayfarm serve`): workers (local ones
// options.localWorkers, remote ones on options.listen, admitted by options' keys) stay
// connected across jobs and keep their bundle caches. Jobs are taken from the store (queued
// or running, highest priority first, and paused ones to keep their place); each accepted
// tile is recorded in the store before it counts, so a service killed at any moment and
// started again continues every job where it was and renders no recorded tile twice. Pause,
// resume, cancel and priority are read from the store (the HTTP API writes them there);
// done and failed are written back with their reasons. `status` gets the workers, the jobs'
// pace and events. `jobsChanged` (may be null) wakes the loop from its poll to read the store
// at once. Runs until SIGINT or SIGTERM, or until `stop` is set.
// Errors: the endpoint, keys or worker binary (as RenderOnFarm's); the store failing (the
// service stops rather than count a tile it could not keep).
Status ServeFarm(service::JobStore& store, service::FarmStatusBoard& status,
                 const FarmOptions& options, const ServeOptions& serve,
                 const util::Wakeup* jobsChanged, const std::atomic<bool>* stop = nullptr);

}  // namespace rayfarm::coordinator
