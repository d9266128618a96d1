#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "common/farm/tile_key.h"
#include "common/render/settings.h"
#include "worker/bundle_cache.h"

namespace rayfarm::worker {

// A tile job accepted for rendering: its bundle is cached and its settings are valid.
struct Job {
    farm::TileKey key;
    render::RenderSettings settings;
    std::shared_ptr<CachedBundle> bundle;
    uint64_t generation = 0;  // the connection the job came on; stale ones are dropped
    std::string workerId;     // this worker's id on that connection, for log lines
};

}  // namespace rayfarm::worker
