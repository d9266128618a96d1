#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "common/geometry/vec.h"
#include "common/render/filter.h"
#include "common/render/reconstruction.h"
#include "common/render/settings.h"

namespace rayfarm::render {

// A rectangle of pixels [x0, x1) x [y0, y1).
struct TileRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int width() const { return x1 - x0; }
    int height() const { return y1 - y0; }
    int pixels() const { return width() * height(); }
    bool operator==(const TileRect&) const = default;
};

struct RayCounts {
    uint64_t camera = 0;
    uint64_t shadow = 0;
    uint64_t reflection = 0;
    uint64_t refraction = 0;

    uint64_t total() const { return camera + shadow + reflection + refraction; }
    RayCounts& operator+=(const RayCounts& o) {
        camera += o.camera;
        shadow += o.shadow;
        reflection += o.reflection;
        refraction += o.refraction;
        return *this;
    }
};

// How a frame is cut into tiles, and which pixels of a tile the tile can reconstruct alone.
// A pixel is *interior* to its tile when every sub-pixel cell of its filter window that lies
// inside the image also lies inside the tile. The others, the tile's edge pixels that face a
// neighbour tile, are *band* pixels: they are finished by the assembler from partial sums
// (see reconstruction.h) that each tile they touch computes from its own samples.
//
// A crop (RenderSettings::crop) renders only the pixels of its window, but the window's edge
// pixels reach half a pixel into the pixels around it. So the tiles cover the *traced* region,
// the window grown by one pixel where the filter reaches out (clipped to the frame), and the
// samples of that ring are traced (the same numbers as in the whole frame: they are a function
// of the pixel) to give partials and interior sums, but the ring's own pixels are never
// reconstructed: only pixels of the window are interior or band. Without a crop the window and
// the traced region are the frame.
class FrameLayout {
public:
    FrameLayout(int width, int height, int tileSize, const Filter& filter);
    // The layout `settings` renders with: its frame, tile size and crop.
    FrameLayout(const RenderSettings& settings, const Filter& filter);

    // The frame's, whatever the crop: reconstruction clips the filter at the frame's edges.
    int width() const { return width_; }
    int height() const { return height_; }
    // The pixels the image holds: the crop window, or the whole frame.
    const TileRect& window() const { return window_; }
    // The pixels whose samples are traced: the window and the ring its filter reaches.
    const TileRect& traced() const { return traced_; }
    int tileSize() const { return tileSize_; }
    int tilesX() const { return tilesX_; }
    int tilesY() const { return tilesY_; }
    int tileCount() const { return tilesX_ * tilesY_; }
    int samplesPerAxis() const { return n_; }
    int samplesPerPixel() const { return n_ * n_; }

    TileRect Tile(int index) const;         // tiles of the traced region in row-major order
    int TileIndexOf(int px, int py) const;  // for pixels of the traced region
    bool IsInterior(const TileRect& tile, int px, int py) const;  // false outside the window
    // The tile's interior pixels, which always form a rectangle: the tile less its one-pixel
    // edge on each side that faces a neighbour tile, and less what lies outside the window
    // (empty when nothing is left).
    TileRect InteriorOf(const TileRect& tile) const;
    // For pixels of the window.
    bool IsBand(int px, int py) const { return !IsInterior(Tile(TileIndexOf(px, py)), px, py); }

    // Calls visit(px, py, k) for every partial sum that `tile` contributes to band pixels: for
    // each band pixel p in the tile grown by one pixel (row-major), each source pixel
    // q = p + neighbour k (in kNeighbourhood order) that lies in the tile. The canonical
    // order in which a TileResult carries its partials.
    template <typename Visit>
    void ForEachBorderPartial(const TileRect& tile, const Visit& visit) const;

private:
    int width_, height_, tileSize_;
    TileRect window_, traced_;
    int tilesX_, tilesY_, n_, extent_;
};

// What rendering one tile produces, on a worker or a local thread.
struct TileResult {
    int tileIndex = -1;
    TileRect rect;
    // Reconstructed interior pixels, in row-major order over the rect, band pixels skipped.
    std::vector<Color> interiorPixels;
    // Partial sums for band pixels, in FrameLayout::ForEachBorderPartial order.
    std::vector<Color> borderPartials;
    RayCounts rays;
    double seconds = 0;
};

template <typename Visit>
void FrameLayout::ForEachBorderPartial(const TileRect& tile, const Visit& visit) const {
    if (extent_ == 0) return;  // nothing reaches across a tile edge
    // Band pixels are pixels of the window; the ring a crop traces around it only gives.
    const int x0 = std::max(window_.x0, tile.x0 - 1), x1 = std::min(window_.x1, tile.x1 + 1);
    const int y0 = std::max(window_.y0, tile.y0 - 1), y1 = std::min(window_.y1, tile.y1 + 1);
    // The tile's interior pixels contribute no partials: a row through the interior jumps
    // over it (the coordinator walks every tile of a farm through here, tens of thousands a
    // second). Window pixels just outside the tile face it, so they are band pixels of their
    // own tile.
    const TileRect inner = InteriorOf(tile);
    for (int py = y0; py < y1; ++py) {
        const bool rowCrossesInterior = py >= inner.y0 && py < inner.y1 && inner.x0 < inner.x1;
        for (int px = x0; px < x1; ++px) {
            if (rowCrossesInterior && px == inner.x0) {
                px = inner.x1 - 1;
                continue;
            }
            for (int k = 0; k < kNeighbourhood; ++k) {
                const int qx = px + NeighbourDx(k), qy = py + NeighbourDy(k);
                if (qx >= tile.x0 && qx < tile.x1 && qy >= tile.y0 && qy < tile.y1) {
                    visit(px, py, k);
                }
            }
        }
    }
}

}  // namespace rayfarm::render
