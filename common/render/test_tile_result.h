#pragma once

// A tile result of exactly the right shape, for the tests and benchmarks that play a worker
// (forged, measured or replayed results; not part of the renderer).

#include <cstdint>

#include "common/render/tile.h"

namespace rayfarm::render::test {

// The result for `tileIndex` of `layout`: every interior pixel `interior`, every border
// partial `partial`, and the camera rays of the tile's samples; nothing else traced.
inline TileResult ResultOfShape(const FrameLayout& layout, int tileIndex, Color interior,
                                Color partial) {
    TileResult result;
    result.tileIndex = tileIndex;
    result.rect = layout.Tile(tileIndex);
    result.interiorPixels.assign(size_t(layout.InteriorOf(result.rect).pixels()), interior);
    layout.ForEachBorderPartial(result.rect,
                                [&](int, int, int) { result.borderPartials.push_back(partial); });
    result.rays.camera = uint64_t(result.rect.pixels()) * uint64_t(layout.samplesPerPixel());
    return result;
}

}  // namespace rayfarm::render::test
