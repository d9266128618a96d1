#include "worker/render_thread.h"

#include <chrono>
#include <new>

#include "common/farm/convert.h"
#include "common/farm/tile_key.h"
#include "common/util/log.h"

namespace rayfarm::worker {

RenderThread::RenderThread(JobQueue& queue, zmq::context_t& context, const ResultChannel& results,
                           RenderHooks hooks, int threadIndex)
    : queue_(queue), results_(context, results), hooks_(hooks), threadIndex_(threadIndex) {}

void RenderThread::Run() {
    while (std::optional<Job> job = queue_.Pop()) {
        if (!Serve(*job)) return;
    }
}

bool RenderThread::Serve(const Job& job) {
    // The worker refuses jobs beyond its limits before they come here (JobLimits); this is
    // the backstop for a machine whose memory others took meanwhile. One tile fails, the
    // thread and the worker live on.
    try {
        return TryServe(job);
    } catch (const std::bad_alloc&) {
        rendererBundle_.reset();
        renderer_.reset();
        spdlog::error("worker {} thread {}: {}: out of memory", job.workerId, threadIndex_,
                      farm::Describe(job.key));
        Answer(job,
               farm::TileFailedMessage(job.key, "worker " + job.workerId + " ran out of memory",
                                       farm::TileFailure::kTile));
        return true;
    }
}

bool RenderThread::TryServe(const Job& job) {
    const render::World* world = WorldFor(job);
    if (!world) return true;
    render::TileRenderer& renderer = RendererFor(job, *world);
    const int tileCount = renderer.layout().tileCount();
    if (job.key.tileIndex < 0 || job.key.tileIndex >= tileCount) {
        Answer(job, farm::TileFailedMessage(job.key,
                                            "tile index " + std::to_string(job.key.tileIndex) +
                                                " out of range (" + std::to_string(tileCount) +
                                                " tiles)",
                                            farm::TileFailure::kTile));
        return true;
    }
    if (hooks_.failEveryTile) {
        Answer(job, farm::TileFailedMessage(job.key, "injected failure (--test-fail-every-tile)",
                                            farm::TileFailure::kTile));
        return true;
    }
    render::TileResult result = renderer.Render(job.key.tileIndex);
    if (hooks_.tileDelayMs > 0 &&
        !queue_.SleepUnlessCancelled(job.key, std::chrono::milliseconds(hooks_.tileDelayMs))) {
        return false;
    }
    // Cancelled meanwhile: the pixels are not wanted (another copy won); a short answer
    // returns the credit without shipping them.
    if (queue_.TakeCancelled(job.key)) {
        Answer(job, farm::TileFailedMessage(job.key, "cancelled", farm::TileFailure::kCancelled));
        return true;
    }
    proto::Envelope envelope;
    farm::ToProto(result, job.key, envelope.mutable_tile_result());
    Answer(job, envelope);
    return true;
}

const render::World* RenderThread::WorldFor(const Job& job) {
    CachedBundle& cached = *job.bundle;
    const std::optional<double> buildSeconds = cached.BuildWorldOnce();
    if (buildSeconds && cached.world()) {
        spdlog::info("worker {} thread {}: scene {} (bundle {}) ready in {:.2f} s", job.workerId,
                     threadIndex_, cached.bundle().mainFile, cached.hash(), *buildSeconds);
    }
    if (!cached.world()) {
        spdlog::error("worker {}: {}: cannot load the scene bundle: {}", job.workerId,
                      farm::Describe(job.key), cached.error());
        Answer(job, farm::TileFailedMessage(job.key, cached.error(), farm::TileFailure::kBundle));
    }
    return cached.world();
}

render::TileRenderer& RenderThread::RendererFor(const Job& job, const render::World& world) {
    if (!renderer_ || rendererBundle_ != job.bundle ||
        !farm::SameSettings(rendererSettings_, job.settings)) {
        renderer_ = std::make_unique<render::TileRenderer>(world, job.settings);
        rendererBundle_ = job.bundle;
        rendererSettings_ = job.settings;
    }
    return *renderer_;
}

void RenderThread::Answer(const Job& job, const proto::Envelope& envelope) {
    results_.Send(job.generation, envelope);
}

}  // namespace rayfarm::worker
