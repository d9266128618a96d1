#pragma once

#include <cstdint>
#include <vector>

#include "common/render/adaptive_sampling.h"
#include "common/render/filter.h"
#include "common/render/integrator.h"
#include "common/render/tile.h"

namespace rayfarm::render {

// Traces every camera sample of a tile, reconstructs the pixels the tile can finish alone and
// returns, for the rest, the partial sums of its own samples (see FrameLayout). One per thread: it
// reuses a scratch buffer from tile to tile, so the sample loop allocates nothing. What rendering a
// tile of `settings` holds in memory, for the frame's largest tile, in bytes: a worker weighs a job
// with it before accepting, so a tile it cannot afford is refused instead of ending in
// std::bad_alloc. Upper bounds, exact for the sample grid.
struct TileMemory {
    uint64_t sampleGridBytes = 0;  // the sub-pixel grid, kept by the TileRenderer across tiles
    uint64_t resultBytes = 0;      // the TileResult's interior pixels and partial sums
    // Both, the result's vectors counted at twice their size (they grow by doubling).
    uint64_t renderBytes() const { return sampleGridBytes + 2 * resultBytes; }
};
TileMemory TileMemoryOf(const RenderSettings& settings);

class TileRenderer {
public:
    TileRenderer(const World& world, const RenderSettings& settings);

    TileResult Render(int tileIndex);
    const FrameLayout& layout() const { return layout_; }
    const Filter& filter() const { return filter_; }

private:
    // Pixel (px, py)'s passes, until its noise estimate or the limits stop it, into the
    // tile's grid (the mean of each cell's samples) at the pixel's first cell `gridCell`.
    void SampleAdaptively(int px, int py, Color* gridCell, int gridWidth, RayCounts& rays);

    RenderSettings settings_;
    Integrator integrator_;
    Filter filter_;
    FrameLayout layout_;
    PassLimits passLimits_;            // one pass each, unless the settings are adaptive
    std::vector<Color> samples_;       // the tile's sub-pixel grid, row-major
    std::vector<Color> pixelSamples_;  // one pixel's samples, as the integrator returns them
    PixelNoise pixelNoise_;            // one pixel's passes so far, when adaptive
};

}  // namespace rayfarm::render
