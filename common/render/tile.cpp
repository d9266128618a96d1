#include "common/render/tile.h"

#include <algorithm>

#include "common/util/check.h"

namespace rayfarm::render {
namespace {

TileRect WindowOf(const RenderSettings& settings) {
    if (!settings.crop) return TileRect{0, 0, settings.width, settings.height};
    const CropWindow& c = *settings.crop;
    return TileRect{c.x0, c.y0, c.x1, c.y1};
}

// The window and the pixels around it that its filter windows reach, inside the frame.
TileRect TracedAround(const TileRect& window, int width, int height, int extent) {
    if (extent == 0) return window;
    return TileRect{std::max(0, window.x0 - 1), std::max(0, window.y0 - 1),
                    std::min(width, window.x1 + 1), std::min(height, window.y1 + 1)};
}

}  // namespace

FrameLayout::FrameLayout(int width, int height, int tileSize, const Filter& filter)
    : FrameLayout(
          [&] {
              RenderSettings whole;
              whole.width = width;
              whole.height = height;
              whole.tileSize = tileSize;
              return whole;
          }(),
          filter) {}

FrameLayout::FrameLayout(const RenderSettings& settings, const Filter& filter)
    : width_(settings.width),
      height_(settings.height),
      tileSize_(settings.tileSize),
      window_(WindowOf(settings)),
      traced_(TracedAround(window_, width_, height_, filter.extent())),
      tilesX_(tileSize_ > 0 ? (traced_.width() + tileSize_ - 1) / tileSize_ : 0),
      tilesY_(tileSize_ > 0 ? (traced_.height() + tileSize_ - 1) / tileSize_ : 0),
      n_(filter.samplesPerAxis()),
      extent_(filter.extent()) {
    RAYFARM_CHECK(width_ > 0 && height_ > 0 && tileSize_ > 0);
    RAYFARM_CHECK(window_.x0 >= 0 && window_.y0 >= 0 && window_.x0 < window_.x1 &&
                  window_.y0 < window_.y1 && window_.x1 <= width_ && window_.y1 <= height_);
}

TileRect FrameLayout::Tile(int index) const {
    RAYFARM_CHECK(index >= 0 && index < tileCount());
    int tx = index % tilesX_;
    int ty = index / tilesX_;
    TileRect r;
    r.x0 = traced_.x0 + tx * tileSize_;
    r.y0 = traced_.y0 + ty * tileSize_;
    r.x1 = std::min(traced_.x1, r.x0 + tileSize_);
    r.y1 = std::min(traced_.y1, r.y0 + tileSize_);
    return r;
}

int FrameLayout::TileIndexOf(int px, int py) const {
    return ((py - traced_.y0) / tileSize_) * tilesX_ + (px - traced_.x0) / tileSize_;
}

bool FrameLayout::IsInterior(const TileRect& tile, int px, int py) const {
    if (px < window_.x0 || px >= window_.x1 || py < window_.y0 || py >= window_.y1) return false;
    if (extent_ == 0) return true;
    // The window reaches at most one pixel out (extent < N), so only the neighbours matter,
    // and every one a window pixel needs lies in the traced region.
    bool left = px == tile.x0 && px > traced_.x0;
    bool right = px == tile.x1 - 1 && px < traced_.x1 - 1;
    bool top = py == tile.y0 && py > traced_.y0;
    bool bottom = py == tile.y1 - 1 && py < traced_.y1 - 1;
    return !(left || right || top || bottom);
}

TileRect FrameLayout::InteriorOf(const TileRect& tile) const {
    TileRect inner = tile;
    if (extent_ > 0) {
        if (tile.x0 > traced_.x0) ++inner.x0;
        if (tile.x1 < traced_.x1) --inner.x1;
        if (tile.y0 > traced_.y0) ++inner.y0;
        if (tile.y1 < traced_.y1) --inner.y1;
    }
    inner.x0 = std::max(inner.x0, window_.x0);
    inner.x1 = std::min(inner.x1, window_.x1);
    inner.y0 = std::max(inner.y0, window_.y0);
    inner.y1 = std::min(inner.y1, window_.y1);
    if (inner.x0 >= inner.x1 || inner.y0 >= inner.y1)
        return TileRect{tile.x0, tile.y0, tile.x0, tile.y0};
    return inner;
}

}  // namespace rayfarm::render
