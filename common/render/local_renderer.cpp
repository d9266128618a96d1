#include "common/render/local_renderer.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "common/render/assembler.h"
#include "common/render/tile_order.h"
#include "common/render/tile_renderer.h"
#include "common/util/stopwatch.h"

namespace rayfarm::render {

RenderOutput RenderLocal(const World& world, const RenderSettings& settings, int threads,
                         const ProgressCallback& progress) {
    util::Stopwatch clock;
    const Filter filter(settings.filter, settings.samplesPerAxis, settings.filterSigma);
    const FrameLayout layout(settings, filter);
    Assembler assembler(layout, filter);
    threads = std::max(1, threads);

    // Spread over the frame, so that the progress callback's tiles done estimate the work
    // done (tile_order.h).
    const std::vector<int> order = SpreadTileOrder(layout.tilesX(), layout.tilesY());
    std::atomic<int> nextTile{0};
    std::mutex mutex;
    std::condition_variable tileDone;
    auto work = [&] {
        TileRenderer renderer(world, settings);
        for (int tile = nextTile++; tile < layout.tileCount(); tile = nextTile++) {
            TileResult result = renderer.Render(order[size_t(tile)]);
            std::lock_guard lock(mutex);
            Status status = assembler.Add(result);
            RAYFARM_CHECK(status.ok());  // our own tiles always have the right shape
            tileDone.notify_one();
        }
    };
    std::vector<std::thread> pool;
    pool.reserve(size_t(threads));
    for (int i = 0; i < threads; ++i) pool.emplace_back(work);
    {
        std::unique_lock lock(mutex);
        while (!assembler.Complete()) {
            tileDone.wait_for(lock, std::chrono::milliseconds(250));
            if (progress) {
                int done = assembler.tilesDone();
                lock.unlock();
                progress(done, layout.tileCount());
                lock.lock();
            }
        }
    }
    for (std::thread& t : pool) t.join();

    RenderOutput output;
    output.rays = assembler.rays();
    output.image = assembler.Finish();
    output.seconds = clock.Seconds();
    output.tiles = layout.tileCount();
    output.threads = threads;
    return output;
}

}  // namespace rayfarm::render
