#include "common/render/assembler.h"

#include <algorithm>
#include <string>

#include "common/render/reconstruction.h"

namespace rayfarm::render {

Assembler::Assembler(const FrameLayout& layout, const Filter& filter)
    : layout_(layout),
      filter_(filter),
      bandSlot_(size_t(layout.window().pixels()), -1),
      done_(size_t(layout.tileCount()), 0),
      tileRays_(size_t(layout.tileCount())) {
    const TileRect& window = layout.window();
    image_.width = window.width();
    image_.height = window.height();
    image_.pixels.assign(size_t(image_.width) * image_.height, Color(0.0f));
    int32_t slots = 0;
    for (int y = window.y0; y < window.y1; ++y) {
        for (int x = window.x0; x < window.x1; ++x) {
            if (layout.IsBand(x, y)) bandSlot_[SlotIndex(x, y)] = slots++;
        }
    }
    partials_.assign(size_t(slots) * kNeighbourhood, Color(0.0f));
    partialSeen_.assign(partials_.size(), 0);
}

Status Assembler::CheckShape(const TileResult& result) const {
    if (result.tileIndex < 0 || result.tileIndex >= layout_.tileCount()) {
        return Status::Error("tile index " + std::to_string(result.tileIndex) + " out of range");
    }
    const TileRect rect = layout_.Tile(result.tileIndex);
    if (!(rect == result.rect)) {
        return Status::Error("tile " + std::to_string(result.tileIndex) +
                             " has the wrong rectangle");
    }
    const size_t interior = size_t(layout_.InteriorOf(rect).pixels());
    size_t partials = 0;
    layout_.ForEachBorderPartial(rect, [&](int, int, int) { ++partials; });
    if (result.interiorPixels.size() != interior || result.borderPartials.size() != partials) {
        return Status::Error("tile " + std::to_string(result.tileIndex) + " carries " +
                             std::to_string(result.interiorPixels.size()) + " pixels and " +
                             std::to_string(result.borderPartials.size()) + " partials; expected " +
                             std::to_string(interior) + " and " + std::to_string(partials));
    }
    return Status::Ok();
}

Status Assembler::Add(const TileResult& result, bool* accepted) {
    if (accepted) *accepted = false;
    RAYFARM_RETURN_IF_ERROR(CheckShape(result));
    if (done_[size_t(result.tileIndex)]) return Status::Ok();

    const TileRect rect = layout_.Tile(result.tileIndex);
    // Row by row: the interior is a rectangle (FrameLayout::InteriorOf), and the coordinator
    // of a big farm adds tens of thousands of tiles a second.
    const TileRect inner = layout_.InteriorOf(rect);
    const Color* from = result.interiorPixels.data();
    const TileRect& window = layout_.window();
    for (int y = inner.y0; y < inner.y1; ++y, from += inner.width()) {
        std::copy(from, from + inner.width(), &image_.at(inner.x0 - window.x0, y - window.y0));
    }
    size_t next = 0;
    layout_.ForEachBorderPartial(rect, [&](int px, int py, int k) {
        const int32_t slot = bandSlot_[SlotIndex(px, py)];
        RAYFARM_CHECK(slot >= 0);  // the layout names band pixels only
        const size_t index = size_t(slot) * kNeighbourhood + size_t(k);
        partials_[index] = result.borderPartials[next++];
        partialSeen_[index] = 1;
    });
    done_[size_t(result.tileIndex)] = 1;
    ++tilesDone_;
    rays_ += result.rays;
    tileRays_[size_t(result.tileIndex)] = result.rays;
    if (accepted) *accepted = true;
    return Status::Ok();
}

void Assembler::Remove(int index) {
    RAYFARM_CHECK(index >= 0 && index < layout_.tileCount() && done_[size_t(index)]);
    // The interior pixels stay until the tile comes again and overwrites them; the preview
    // shows the tile as pending meanwhile. Its partials must stop counting at once.
    layout_.ForEachBorderPartial(layout_.Tile(index), [&](int px, int py, int k) {
        const int32_t slot = bandSlot_[SlotIndex(px, py)];
        const size_t partial = size_t(slot) * kNeighbourhood + size_t(k);
        partials_[partial] = Color(0.0f);
        partialSeen_[partial] = 0;
    });
    const RayCounts& rays = tileRays_[size_t(index)];
    rays_.camera -= rays.camera;
    rays_.shadow -= rays.shadow;
    rays_.reflection -= rays.reflection;
    rays_.refraction -= rays.refraction;
    tileRays_[size_t(index)] = RayCounts{};
    done_[size_t(index)] = 0;
    --tilesDone_;
}

image::Image Assembler::Finish() {
    RAYFARM_CHECK(Complete());
    // The frame's size, not the window's: the filter is clipped at the frame's edges only.
    const int w = layout_.width(), h = layout_.height();
    const TileRect& window = layout_.window();
    for (int y = window.y0; y < window.y1; ++y) {
        for (int x = window.x0; x < window.x1; ++x) {
            const int32_t slot = bandSlot_[SlotIndex(x, y)];
            if (slot < 0) continue;
            image_.at(x - window.x0, y - window.y0) =
                CombinePartials(filter_, x, y, w, h, [&](int k) {
                    const size_t index = size_t(slot) * kNeighbourhood + size_t(k);
                    RAYFARM_CHECK(partialSeen_[index]);  // every tile is in: every partial is
                    return partials_[index];
                });
        }
    }
    return image_;
}

image::Image Assembler::Preview(Color pending) const {
    image::Image preview = image_;
    const int w = layout_.width(), h = layout_.height();
    const TileRect& window = layout_.window();
    for (int y = window.y0; y < window.y1; ++y) {
        for (int x = window.x0; x < window.x1; ++x) {
            Color& shown = preview.at(x - window.x0, y - window.y0);
            if (!done_[size_t(layout_.TileIndexOf(x, y))]) {
                shown = pending;
                continue;
            }
            const int32_t slot = bandSlot_[SlotIndex(x, y)];
            if (slot < 0) continue;
            // A band pixel before all its neighbours arrive: an approximation from the
            // partials at hand.
            Color sum(0.0f);
            for (int k = 0; k < kNeighbourhood; ++k) {
                const size_t index = size_t(slot) * kNeighbourhood + size_t(k);
                if (partialSeen_[index]) sum += partials_[index];
            }
            shown = sum / WeightSum(filter_, x, y, w, h);
        }
    }
    return preview;
}

}  // namespace rayfarm::render
