#pragma once

#include <vector>

#include "common/render/filter.h"
#include "common/render/integrator.h"
#include "common/render/tile.h"

namespace rayfarm::render {

// Traces every camera sample of a tile, reconstructs the pixels the tile can finish alone and
// returns, for the rest, the partial sums of its own samples (see FrameLayout). One per thread: it reuses a scratch
// buffer from tile to tile, so the sample loop allocates nothing.
class TileRenderer {
public:
    TileRenderer(const World& world, const RenderSettings& settings);

    TileResult Render(int tileIndex);
    const FrameLayout& layout() const { return layout_; }
    const Filter& filter() const { return filter_; }

private:
    RenderSettings settings_;
    Integrator integrator_;
    Filter filter_;
    FrameLayout layout_;
    std::vector<Color> samples_;  // the tile's sub-pixel grid, row-major
    std::vector<Color> pixelSamples_;  // one pixel's samples, as the integrator returns them
};

}  // namespace rayfarm::render
