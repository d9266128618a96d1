#include "cli/memory_estimate.h"

#include <algorithm>
#include <cstdio>
#include <fstream>

namespace rayfarm::cli {
namespace {

// Bytes per pixel of the frame: the assembler's linear RGB floats (12) and band-slot index (4),
// and the writer's copy (up to 12 for float formats). The band pixels' partial sums, a few
// percent of the frame at the usual tile sizes, are left out.
constexpr uint64_t kFrameBytesPerPixel = 12 + 4 + 12;
// Per camera sample of a thread's tile: one linear RGB float colour.
constexpr uint64_t kBytesPerSample = 12;

}  // namespace

MemoryEstimate EstimateRenderMemory(const render::RenderSettings& settings, int threads) {
    MemoryEstimate estimate;
    const uint64_t pixels = uint64_t(settings.width) * uint64_t(settings.height);
    estimate.frameBytes = pixels * kFrameBytesPerPixel;
    // A tile is at most tile x tile pixels, and never more than the frame.
    const uint64_t tileWidth = uint64_t(std::min(settings.tileSize, settings.width));
    const uint64_t tileHeight = uint64_t(std::min(settings.tileSize, settings.height));
    const uint64_t samplesPerPixel = uint64_t(settings.samplesPerAxis) * settings.samplesPerAxis;
    // The tile's grid of samples plus its reconstructed pixels on their way to the frame.
    estimate.perThreadBytes =
        tileWidth * tileHeight * (samplesPerPixel * kBytesPerSample + kBytesPerSample);
    estimate.threads = threads;
    return estimate;
}

std::optional<uint64_t> MemoryAvailable() {
    std::ifstream meminfo("/proc/meminfo");
    std::string key;
    uint64_t kilobytes = 0;
    std::string unit;
    while (meminfo >> key >> kilobytes >> unit) {
        if (key == "MemAvailable:") return kilobytes * 1024;
    }
    return std::nullopt;
}

std::string FormatBytes(uint64_t bytes) {
    char text[32];
    if (bytes >= (uint64_t(1) << 30)) {
        std::snprintf(text, sizeof text, "%.1f GB", double(bytes) / double(uint64_t(1) << 30));
    } else {
        std::snprintf(text, sizeof text, "%.0f MB", double(bytes) / double(1 << 20));
    }
    return text;
}

std::string MemoryRefusal(const MemoryEstimate& estimate, uint64_t available) {
    if (estimate.total() <= available) return "";
    return "this render needs about " + FormatBytes(estimate.total()) + " (the frame " +
           FormatBytes(estimate.frameBytes) + ", " + std::to_string(estimate.threads) +
           (estimate.threads == 1 ? " thread" : " threads") + " x " +
           FormatBytes(estimate.perThreadBytes) + " of tile samples) but " +
           FormatBytes(available) +
           " is available; lower --width and --height (the frame), --spp or --tile (the tile "
           "samples) or --threads";
}

}  // namespace rayfarm::cli
