#pragma once

#include <cstdint>
#include <string>

#include "common/render/settings.h"
#include "common/settings/setting_table.h"
#include "common/util/status.h"

namespace rayfarm::worker {

// What this worker agrees to render, whatever a coordinator asks: a rogue or broken one must
// not exhaust its memory (a tile of 4096x4096 pixels at 64x64 samples needs 768 GiB) or pin its
// cores for hours with settings the wire allows. The sample, light and depth caps default to
// the settings table's limits (what the wire admits), so an honest render is never refused
// for them; a worker's owner may lower them.
struct JobLimits {
    uint64_t maxTileBytes = 0;  // memory a render thread may hold for one tile (TileJobBytes)
    int maxSamplesPerAxis = settings::kSamplesPerAxis.max;
    int maxLightSamples = settings::kLightSamples.max;
    int maxDepth = settings::kMaxDepth.max;
};

// Bytes a render thread holds at the peak of one tile of `settings`: the renderer's sample grid
// and result (render::TileMemoryOf), then the result packed into its message and that
// message's frame.
uint64_t TileJobBytes(const render::RenderSettings& settings);

// The default of JobLimits::maxTileBytes: a quarter of the memory this machine has (or its
// cgroup allows, when less), shared by `threads` render threads that each hold a tile.
uint64_t DefaultMaxTileBytes(int threads);

// Ok when a job of `settings` fits; otherwise the reason, which names the setting, what the
// job asks, this worker's limit and the flag that raises it.
Status CheckJob(const JobLimits& limits, const render::RenderSettings& settings);

// "3.2 GiB", "512 MiB", "640 B": sizes for people.
std::string ByteSize(uint64_t bytes);

}  // namespace rayfarm::worker
