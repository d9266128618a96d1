#include "common/render/tile.h"

#include <algorithm>

#include "common/util/check.h"

namespace rayfarm::render {

FrameLayout::FrameLayout(int width, int height, int tileSize, const Filter& filter)
    : width_(width),
      height_(height),
      tileSize_(tileSize),
      tilesX_((width + tileSize - 1) / tileSize),
      tilesY_((height + tileSize - 1) / tileSize),
      n_(filter.samplesPerAxis()),
      extent_(filter.extent()) {
    RAYFARM_CHECK(width > 0 && height > 0 && tileSize > 0);
}

TileRect FrameLayout::Tile(int index) const {
    RAYFARM_CHECK(index >= 0 && index < tileCount());
    int tx = index % tilesX_;
    int ty = index / tilesX_;
    TileRect r;
    r.x0 = tx * tileSize_;
    r.y0 = ty * tileSize_;
    r.x1 = std::min(width_, r.x0 + tileSize_);
    r.y1 = std::min(height_, r.y0 + tileSize_);
    return r;
}

int FrameLayout::TileIndexOf(int px, int py) const {
    return (py / tileSize_) * tilesX_ + px / tileSize_;
}

bool FrameLayout::IsInterior(const TileRect& tile, int px, int py) const {
    if (extent_ == 0) return true;
    // The window reaches at most one pixel out (extent < N), so only the neighbours matter.
    bool left = px == tile.x0 && px > 0;
    bool right = px == tile.x1 - 1 && px < width_ - 1;
    bool top = py == tile.y0 && py > 0;
    bool bottom = py == tile.y1 - 1 && py < height_ - 1;
    return !(left || right || top || bottom);
}

TileRect FrameLayout::InteriorOf(const TileRect& tile) const {
    if (extent_ == 0) return tile;
    TileRect inner = tile;
    if (tile.x0 > 0) ++inner.x0;
    if (tile.x1 < width_) --inner.x1;
    if (tile.y0 > 0) ++inner.y0;
    if (tile.y1 < height_) --inner.y1;
    if (inner.x0 >= inner.x1 || inner.y0 >= inner.y1)
        return TileRect{tile.x0, tile.y0, tile.x0, tile.y0};
    return inner;
}

}  // namespace rayfarm::render
