#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "common/image/image.h"
#include "common/render/filter.h"
#include "common/render/reconstruction.h"
#include "common/render/tile.h"
#include "common/util/status.h"

namespace rayfarm::render {

// Puts a frame together from tile results that arrive in any order, from any thread or
// worker: interior pixels are copied, the partial sums for band pixels are kept until every
// tile a band pixel draws from is in, then the pixel is finished from them with the same
// CombinePartials the tiles use. The result is bit-identical to any tiling.
// The image is the layout's window (a crop, or the whole frame).
//
// Memory: the image, and the partials of band pixels not yet finished. Band pixels are
// finished a tile edge (or corner) at a time, as soon as the tiles it draws from are in, and
// their partials dropped: of a frame dealt in spread order (tile_order.h), at most about a
// third of a float frame's worth waits at once at 32-pixel tiles, where keeping every partial
// to the end took as much again as the frame (bench/NOTES.md, "The coordinator's memory").
// Not thread-safe: one owner feeds it.
class Assembler {
public:
    // Whether tiles may be taken back out (Remove). Finishing a band pixel early loses the
    // partials a removed tile's neighbours sent, so an assembler that allows it keeps every
    // partial until Finish instead.
    enum class Removal { kNever, kAllowed };

    Assembler(const FrameLayout& layout, const Filter& filter, Removal removal = Removal::kNever);

    // Checks the result's shape against the layout; a duplicate tile is ignored (returns Ok,
    // `accepted` false). Errors describe what is malformed.
    Status Add(const TileResult& result, bool* accepted = nullptr);
    // Add's checks alone: Ok when the result fits the layout, which Add then cannot refuse.
    Status CheckShape(const TileResult& result) const;

    // Takes tile `index` back out, as if it had never arrived (its worker was caught lying):
    // its pixels, partials and rays no longer count, and the tile may be added again, when
    // its pixels and partials are overwritten. Requires HasTile(index) and Removal::kAllowed.
    void Remove(int index);

    bool HasTile(int index) const { return done_[size_t(index)] != 0; }
    int tilesDone() const { return tilesDone_; }
    int tileCount() const { return layout_.tileCount(); }
    bool Complete() const { return tilesDone_ == layout_.tileCount(); }
    const RayCounts& rays() const { return rays_; }

    // The finished image, handed over: requires Complete(), and the assembler is spent (no
    // Finish or Preview after it), so that the frame is never copied.
    image::Image Finish();

    // The image so far: finished tiles' interior pixels, band pixels from the partials at
    // hand, and `pending` where a tile has not arrived. For watching a render fill in.
    image::Image Preview(Color pending) const;

private:
    // A tile's band pixels lie in the cells of its 3x3 grid of {first column, the columns
    // between, last column} x {first row, the rows between, last row}, cell 4 (the middle)
    // excepted: its edges and corners. The band pixels of one cell draw from the same tiles
    // (the tile and those across the edge or corner), so a cell is finished at once: a *part*.
    // The partials it is sent are kept by sender, a section each, in the order the sender
    // ships them (ForEachBorderPartial: pixels row-major, then k), which is the order
    // finishing takes them.
    struct Part {
        std::vector<Color> partials;  // the sections in the order they arrived
        // Where the section from each tile around the part's own starts (by its place in the
        // 3x3 tiles around, row-major, 4 the tile itself); -1 until it arrives.
        std::array<int32_t, kNeighbourhood> section;
        bool finished = false;  // its pixels hold their final values in image_
        Part() { section.fill(-1); }
    };
    struct TileParts {
        std::array<Part, kNeighbourhood> cells;  // by cell; the middle one stays empty
    };

    // Where frame pixel (px, py) of the window is in image_.
    Color& Pixel(int px, int py) {
        const TileRect& window = layout_.window();
        return image_.at(px - window.x0, py - window.y0);
    }
    // The tile at (dx, dy) in tiles from tile `index`, or -1 past the grid's edge.
    int TileAround(int index, int dx, int dy) const;
    // True once every tile that sends partials to cell `cell` of tile `index` is in.
    bool PartReady(int index, int cell) const;
    void Deposit(const TileResult& result);
    // Finishes the parts that tile `index`'s arrival completed, around it; without Removal,
    // drops their partials.
    void FinishPartsAround(int index);
    // Calls visit(px, py, partialOf) for each band pixel of the part, row-major, where
    // partialOf(k) is the part's next partial from source pixel k's tile, nullptr when that
    // tile's section has not arrived; it must be called for the pixel's in-frame sources in
    // k order, as CombinePartials calls it.
    template <typename Visit>
    void WalkPart(const TileRect& rect, int cell, const Part& part, const Visit& visit) const;

    FrameLayout layout_;
    Filter filter_;
    Removal removal_;
    image::Image image_;
    bool handedOver_ = false;  // Finish gave image_ away
    // By tile: the parts of its band pixels, from the first partial sent to them until all
    // are finished (for good without Removal; while any is open with it).
    std::vector<std::unique_ptr<TileParts>> parts_;
    std::vector<uint8_t> done_;
    std::vector<RayCounts> tileRays_;  // what each tile added to rays_, for Remove
    int tilesDone_ = 0;
    RayCounts rays_;
};

}  // namespace rayfarm::render
