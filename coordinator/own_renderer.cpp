#include "coordinator/own_renderer.h"

#include "common/render/tile_renderer.h"
#include "common/render/world.h"
#include "common/scene/file_source.h"
#include "common/scene/load_world.h"
#include "common/util/log.h"
#include "common/util/stopwatch.h"

namespace rayfarm::coordinator {

OwnRenderer::OwnRenderer(const farm::SceneBundle& bundle, const render::RenderSettings& settings)
    : bundle_(bundle), settings_(settings) {}

OwnRenderer::~OwnRenderer() {
    {
        std::lock_guard lock(mutex_);
        stop_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
}

void OwnRenderer::Request(int tileIndex) {
    {
        std::lock_guard lock(mutex_);
        requests_.push_back(tileIndex);
    }
    if (!thread_.joinable()) {
        thread_ = std::thread([this] { Run(); });
    } else {
        wake_.notify_all();
    }
}

Expected<std::vector<OwnRenderer::Rendered>> OwnRenderer::Take() {
    std::lock_guard lock(mutex_);
    if (!error_.empty()) return Status::Error(error_);
    std::vector<Rendered> done = std::move(rendered_);
    rendered_.clear();
    return done;
}

void OwnRenderer::Run() {
    util::Stopwatch clock;
    scene::MemoryFileSource files(bundle_.files);
    Expected<scene::LoadedWorld> loaded = scene::LoadWorld(bundle_.mainFile, bundle_.format, files);
    if (!loaded.ok()) {
        std::lock_guard lock(mutex_);
        error_ = "verification: the coordinator cannot build the scene to render a tile itself: " +
                 loaded.status().message();
        return;
    }
    spdlog::info(
        "farm: verification: the coordinator built the scene in {:.2f} s to render "
        "tiles itself",
        clock.Seconds());
    render::TileRenderer renderer(loaded->world, settings_);
    for (;;) {
        int tileIndex = -1;
        {
            std::unique_lock lock(mutex_);
            wake_.wait(lock, [&] { return stop_ || !requests_.empty(); });
            if (stop_) return;
            tileIndex = requests_.front();
            requests_.pop_front();
        }
        render::TileResult result = renderer.Render(tileIndex);
        std::lock_guard lock(mutex_);
        rendered_.push_back({tileIndex, std::move(result)});
    }
}

}  // namespace rayfarm::coordinator
