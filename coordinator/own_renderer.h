#pragma once

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "common/farm/bundle.h"
#include "common/render/settings.h"
#include "common/render/tile.h"
#include "common/util/status.h"

namespace rayfarm::coordinator {

// The coordinator renders a tile itself only for verification (--verify): the check of a held
// result when no other worker is left, and the third opinion when two workers disagree. It
// trusts no peer for these, so they are its own, with the same code the workers run
// (LoadWorld, then a TileRenderer), hence the same bytes.
//
// The world (and its BVH) is built on the first request only: a render without verification,
// or whose checks all go to workers, never builds one here. Tiles render on one background
// thread, so the broker loop keeps answering heartbeats meanwhile.
class OwnRenderer {
public:
    OwnRenderer(const farm::SceneBundle& bundle, const render::RenderSettings& settings);
    ~OwnRenderer();  // waits for the tile being rendered, drops the rest
    OwnRenderer(const OwnRenderer&) = delete;
    OwnRenderer& operator=(const OwnRenderer&) = delete;

    // Queues tile `tileIndex`; starts the thread on first use.
    void Request(int tileIndex);

    struct Rendered {
        int tileIndex;
        render::TileResult result;
    };
    // The tiles finished since the last call, in the order they were requested. Errors when
    // the scene cannot be built here (the message names the scene and why); nothing more is
    // rendered then.
    [[nodiscard]] Expected<std::vector<Rendered>> Take();

    bool started() const { return thread_.joinable(); }

private:
    void Run();

    const farm::SceneBundle& bundle_;
    const render::RenderSettings settings_;
    std::mutex mutex_;
    std::condition_variable wake_;
    std::deque<int> requests_;        // guarded by mutex_
    std::vector<Rendered> rendered_;  // guarded by mutex_
    std::string error_;               // guarded by mutex_; the world could not be built
    bool stop_ = false;               // guarded by mutex_
    std::thread thread_;
};

}  // namespace rayfarm::coordinator
