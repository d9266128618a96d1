#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "common/render/settings.h"

namespace rayfarm::cli {

// What a render will hold in memory on this machine, estimated from its settings alone (the
// scene and its BVH come on top): the frame the tiles are assembled into plus the copy the
// image writer encodes, and each render thread's tile of camera samples.
struct MemoryEstimate {
    uint64_t frameBytes = 0;      // the assembled frame and the writer's copy
    uint64_t perThreadBytes = 0;  // one thread's tile buffers
    int threads = 0;              // render threads on this machine
    uint64_t total() const { return frameBytes + perThreadBytes * uint64_t(threads); }
};

MemoryEstimate EstimateRenderMemory(const render::RenderSettings& settings, int threads);

// MemAvailable from /proc/meminfo, in bytes; none when it cannot be read.
std::optional<uint64_t> MemoryAvailable();

// "1.6 GB", "730 MB".
std::string FormatBytes(uint64_t bytes);

// The refusal when `estimate` exceeds `available`: the estimate, what is available and which
// flags lower it; empty when the render fits.
std::string MemoryRefusal(const MemoryEstimate& estimate, uint64_t available);

}  // namespace rayfarm::cli
