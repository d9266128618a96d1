#pragma once

#include <cstdint>
#include <vector>

#include "common/image/image.h"
#include "common/render/filter.h"
#include "common/render/tile.h"
#include "common/util/huge_page_allocator.h"
#include "common/util/status.h"

namespace rayfarm::render {

// Puts a frame together from tile results that arrive in any order, from any thread or
// worker: interior pixels are copied, the partial sums for band pixels are kept until every
// tile is in, then each band pixel is finished from the partials of the tiles it overlaps
// with the same CombinePartials the tiles use. The result is bit-identical to any tiling.
// The image is the layout's window (a crop, or the whole frame).
// Not thread-safe: one owner feeds it.
class Assembler {
public:
    Assembler(const FrameLayout& layout, const Filter& filter);

    // Checks the result's shape against the layout; a duplicate tile is ignored (returns Ok,
    // `accepted` false). Errors describe what is malformed.
    Status Add(const TileResult& result, bool* accepted = nullptr);
    // Add's checks alone: Ok when the result fits the layout, which Add then cannot refuse.
    Status CheckShape(const TileResult& result) const;

    // Takes tile `index` back out, as if it had never arrived (its worker was caught lying):
    // its pixels, partials and rays no longer count, and the tile may be added again, when
    // its pixels and partials are overwritten. Requires HasTile(index).
    void Remove(int index);

    bool HasTile(int index) const { return done_[size_t(index)] != 0; }
    int tilesDone() const { return tilesDone_; }
    int tileCount() const { return layout_.tileCount(); }
    bool Complete() const { return tilesDone_ == layout_.tileCount(); }
    const RayCounts& rays() const { return rays_; }

    // Finishes the band pixels; requires Complete().
    image::Image Finish();

    // The image so far: finished tiles' interior pixels, band pixels from the partials at
    // hand, and `pending` where a tile has not arrived. For watching a render fill in.
    image::Image Preview(Color pending) const;

private:
    // Where frame pixel (px, py) of the window keeps its band slot.
    size_t SlotIndex(int px, int py) const {
        const TileRect& window = layout_.window();
        return size_t(py - window.y0) * size_t(window.width()) + size_t(px - window.x0);
    }

    FrameLayout layout_;
    Filter filter_;
    image::Image image_;
    // Frame-sized arrays, on huge pages (huge_page_allocator.h).
    util::LargeVector<int32_t>
        bandSlot_;  // per window pixel: its 9 partials start at 9 * slot, or -1
    util::LargeVector<Color> partials_;
    util::LargeVector<uint8_t> partialSeen_;
    std::vector<uint8_t> done_;
    std::vector<RayCounts> tileRays_;  // what each tile added to rays_, for Remove
    int tilesDone_ = 0;
    RayCounts rays_;
};

}  // namespace rayfarm::render
