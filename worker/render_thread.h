#pragma once

#include <memory>
#include <string>
#include <zmq.hpp>

#include "common/render/settings.h"
#include "common/render/tile_renderer.h"
#include "proto/rayfarm.pb.h"
#include "worker/job_queue.h"
#include "worker/result_channel.h"

namespace rayfarm::worker {

// Test hooks of the render threads (hidden flags of rayfarm-worker).
struct RenderHooks {
    // Sleep after every tile, so a fault can be injected while a render is surely under way;
    // a cancel or a stop ends the sleep early.
    int tileDelayMs = 0;
    bool failEveryTile = false;  // answer every tile with a failure (a broken machine)
};

// One render thread: takes jobs from the queue until it stops and answers each one on the
// result channel, with the tile's pixels or a TileFailed.
class RenderThread {
public:
    RenderThread(JobQueue& queue, zmq::context_t& context, const ResultChannel& results,
                 RenderHooks hooks, int threadIndex);

    void Run();

private:
    // Renders `job` and sends its answer. False when the queue stopped meanwhile (no answer).
    bool Serve(const Job& job);
    bool TryServe(const Job& job);  // Serve, but may throw std::bad_alloc
    // The job's World, built on first use; null after answering with the bundle's error.
    const render::World* WorldFor(const Job& job);
    // The renderer of the last job, reused while bundle and settings stay the same (its
    // scratch buffer makes the sample loop allocation-free).
    render::TileRenderer& RendererFor(const Job& job, const render::World& world);
    void Answer(const Job& job, const proto::Envelope& envelope);

    JobQueue& queue_;
    ResultSender results_;
    RenderHooks hooks_;
    int threadIndex_;
    std::shared_ptr<CachedBundle> rendererBundle_;
    render::RenderSettings rendererSettings_;
    std::unique_ptr<render::TileRenderer> renderer_;
};

}  // namespace rayfarm::worker
