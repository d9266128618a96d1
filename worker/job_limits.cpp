#include "worker/job_limits.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "common/render/tile_renderer.h"

namespace rayfarm::worker {
namespace {

// The share of the machine's memory that all render threads' tiles may take together; the
// rest is the scene, the bundle cache, queued results and whatever else the machine runs.
constexpr uint64_t kTileShareDivisor = 4;

uint64_t PhysicalMemoryBytes() {
    const long pages = sysconf(_SC_PHYS_PAGES);
    const long pageSize = sysconf(_SC_PAGESIZE);
    if (pages <= 0 || pageSize <= 0) return uint64_t(1) << 30;  // unknown: assume a small machine
    return uint64_t(pages) * uint64_t(pageSize);
}

// A container's memory limit (cgroup v2), which the kernel enforces with the OOM killer long
// before the machine's memory is gone; none when the file is absent or says "max".
uint64_t CgroupLimitBytes() {
    std::ifstream in("/sys/fs/cgroup/memory.max");
    uint64_t limit = 0;
    if (in >> limit && limit > 0) return limit;
    return UINT64_MAX;
}

// `asked` names the setting and its value: "max depth 500".
Status Refusal(const std::string& asked, const std::string& limit, const char* flag) {
    return Status::Error(asked + " is more than this worker allows (" + limit +
                         "; raise it with rayfarm-worker " + flag + ")");
}

}  // namespace

uint64_t TileJobBytes(const render::RenderSettings& settings) {
    const render::TileMemory memory = render::TileMemoryOf(settings);
    return memory.renderBytes() + 2 * memory.resultBytes;
}

uint64_t DefaultMaxTileBytes(int threads) {
    const uint64_t available = std::min(PhysicalMemoryBytes(), CgroupLimitBytes());
    return available / kTileShareDivisor / uint64_t(std::max(1, threads));
}

Status CheckJob(const JobLimits& limits, const render::RenderSettings& settings) {
    const auto grid = [](int n) { return std::to_string(n) + "x" + std::to_string(n); };
    if (settings.samplesPerAxis > limits.maxSamplesPerAxis) {
        return Refusal("samples per pixel " + grid(settings.samplesPerAxis),
                       grid(limits.maxSamplesPerAxis), "--max-spp");
    }
    if (settings.lightSamples > limits.maxLightSamples) {
        return Refusal("light samples " + std::to_string(settings.lightSamples),
                       std::to_string(limits.maxLightSamples), "--max-light-samples");
    }
    if (settings.maxDepth > limits.maxDepth) {
        return Refusal("max depth " + std::to_string(settings.maxDepth),
                       std::to_string(limits.maxDepth), "--max-depth");
    }
    if (const uint64_t bytes = TileJobBytes(settings); bytes > limits.maxTileBytes) {
        const int w = std::min(settings.tileSize, settings.width);
        const int h = std::min(settings.tileSize, settings.height);
        return Refusal("the memory of a tile of " + std::to_string(w) + "x" + std::to_string(h) +
                           " pixels at " + grid(settings.samplesPerAxis) + " samples, " +
                           ByteSize(bytes) + ",",
                       ByteSize(limits.maxTileBytes) + " a tile",
                       "--max-tile-memory, or render with smaller tiles");
    }
    return Status::Ok();
}

std::string ByteSize(uint64_t bytes) {
    static constexpr const char* kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    double value = double(bytes);
    size_t unit = 0;
    while (value >= 1024 && unit + 1 < std::size(kUnits)) {
        value /= 1024;
        ++unit;
    }
    char text[32];
    std::snprintf(text, sizeof text, unit == 0 ? "%.0f %s" : "%.1f %s", value, kUnits[unit]);
    return text;
}

}  // namespace rayfarm::worker
