#include "common/render/assembler.h"

#include <algorithm>
#include <string>
#include <utility>

#include "common/util/check.h"

namespace rayfarm::render {

namespace {

// The cell (row-major over {first, between, last} x {first, between, last}) of pixel (px, py)
// of tile `rect`. A one-pixel-wide tile's column is its first; a tile two wide has nothing
// between.
int CellOf(const TileRect& rect, int px, int py) {
    const int cx = px == rect.x0 ? 0 : px == rect.x1 - 1 ? 2 : 1;
    const int cy = py == rect.y0 ? 0 : py == rect.y1 - 1 ? 2 : 1;
    return cy * 3 + cx;
}

// The pixels of cell `cell` of tile `rect`, as CellOf assigns them.
TileRect CellRect(const TileRect& rect, int cell) {
    const auto span = [](int lo, int hi, int c, int* from, int* to) {
        if (c == 0) {
            *from = lo, *to = lo + 1;
        } else if (c == 2) {
            *from = std::max(lo + 1, hi - 1), *to = hi;
        } else {
            *from = lo + 1, *to = std::max(lo + 1, hi - 1);
        }
    };
    TileRect r;
    span(rect.x0, rect.x1, cell % 3, &r.x0, &r.x1);
    span(rect.y0, rect.y1, cell / 3, &r.y0, &r.y1);
    return r;
}

TileRect Clip(const TileRect& r, const TileRect& to) {
    return TileRect{std::max(r.x0, to.x0), std::max(r.y0, to.y0), std::min(r.x1, to.x1),
                    std::min(r.y1, to.y1)};
}

// The place (row-major over the 3x3 tiles around `rect`'s, 4 its own) of the tile that holds
// pixel (qx, qy), a pixel at most one away from the tile.
int PlaceAround(const TileRect& rect, int qx, int qy) {
    const int sx = qx < rect.x0 ? 0 : qx >= rect.x1 ? 2 : 1;
    const int sy = qy < rect.y0 ? 0 : qy >= rect.y1 ? 2 : 1;
    return sy * 3 + sx;
}

}  // namespace

Assembler::Assembler(const FrameLayout& layout, const Filter& filter, Removal removal)
    : layout_(layout),
      filter_(filter),
      removal_(removal),
      parts_(size_t(layout.tileCount())),
      done_(size_t(layout.tileCount()), 0),
      tileRays_(size_t(layout.tileCount())) {
    const TileRect& window = layout.window();
    image_.width = window.width();
    image_.height = window.height();
    image_.pixels.assign(size_t(image_.width) * image_.height, Color(0.0f));
}

int Assembler::TileAround(int index, int dx, int dy) const {
    const int tx = index % layout_.tilesX() + dx, ty = index / layout_.tilesX() + dy;
    if (tx < 0 || ty < 0 || tx >= layout_.tilesX() || ty >= layout_.tilesY()) return -1;
    return ty * layout_.tilesX() + tx;
}

bool Assembler::PartReady(int index, int cell) const {
    // The cell's pixels draw from the tile's own and, where the cell reaches the tile's edge,
    // from the tile across it: the cell grown by one pixel. (A crop may leave some of those
    // tiles with nothing to send; waiting for them too only finishes the part later.)
    const TileRect rect = layout_.Tile(index);
    const TileRect cell_rect = CellRect(rect, cell);
    const int dx0 = cell_rect.x0 == rect.x0 ? -1 : 0, dx1 = cell_rect.x1 == rect.x1 ? 1 : 0;
    const int dy0 = cell_rect.y0 == rect.y0 ? -1 : 0, dy1 = cell_rect.y1 == rect.y1 ? 1 : 0;
    for (int dy = dy0; dy <= dy1; ++dy) {
        for (int dx = dx0; dx <= dx1; ++dx) {
            const int around = TileAround(index, dx, dy);
            if (around >= 0 && !done_[size_t(around)]) return false;
        }
    }
    return true;
}

template <typename Visit>
void Assembler::WalkPart(const TileRect& rect, int cell, const Part& part,
                         const Visit& visit) const {
    const TileRect pixels = Clip(CellRect(rect, cell), layout_.window());
    std::array<int32_t, kNeighbourhood> next = part.section;
    for (int py = pixels.y0; py < pixels.y1; ++py) {
        for (int px = pixels.x0; px < pixels.x1; ++px) {
            if (layout_.IsInterior(rect, px, py)) continue;  // an edge on the frame's edge
            visit(px, py, [&](int k) -> const Color* {
                const int from = PlaceAround(rect, px + NeighbourDx(k), py + NeighbourDy(k));
                if (next[size_t(from)] < 0) return nullptr;
                return &part.partials[size_t(next[size_t(from)]++)];
            });
        }
    }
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
    Deposit(result);
    done_[size_t(result.tileIndex)] = 1;
    ++tilesDone_;
    rays_ += result.rays;
    tileRays_[size_t(result.tileIndex)] = result.rays;
    FinishPartsAround(result.tileIndex);
    if (accepted) *accepted = true;
    return Status::Ok();
}

void Assembler::Deposit(const TileResult& result) {
    // The partials go to parts of the tiles around this one (its own included), each part
    // getting one section from it: counted first, so that every section is allocated once
    // and at its size.
    const int index = result.tileIndex;
    const TileRect& rect = result.rect;
    std::array<TileRect, kNeighbourhood> around{};
    for (int place = 0; place < kNeighbourhood; ++place) {
        const int tile = TileAround(index, place % 3 - 1, place / 3 - 1);
        if (tile >= 0) around[size_t(place)] = layout_.Tile(tile);
    }
    std::array<std::array<int32_t, kNeighbourhood>, kNeighbourhood> count{};  // [place][cell]
    layout_.ForEachBorderPartial(rect, [&](int px, int py, int) {
        const int place = PlaceAround(rect, px, py);
        ++count[size_t(place)][size_t(CellOf(around[size_t(place)], px, py))];
    });
    std::array<std::array<Color*, kNeighbourhood>, kNeighbourhood> write{};
    for (int place = 0; place < kNeighbourhood; ++place) {
        for (int cell = 0; cell < kNeighbourhood; ++cell) {
            const int32_t n = count[size_t(place)][size_t(cell)];
            if (n == 0) continue;
            const int tile = TileAround(index, place % 3 - 1, place / 3 - 1);
            std::unique_ptr<TileParts>& parts = parts_[size_t(tile)];
            if (!parts) parts = std::make_unique<TileParts>();
            Part& part = parts->cells[size_t(cell)];
            // This tile, seen from that one: the place across.
            int32_t& section = part.section[size_t(kNeighbourhood - 1 - place)];
            RAYFARM_CHECK(section < 0 && !part.finished);  // a tile not in sends once
            section = int32_t(part.partials.size());
            part.partials.reserve(part.partials.size() + size_t(n));  // exactly: no slack
            part.partials.resize(part.partials.size() + size_t(n));
            write[size_t(place)][size_t(cell)] = part.partials.data() + section;
        }
    }
    const Color* from = result.borderPartials.data();
    layout_.ForEachBorderPartial(rect, [&](int px, int py, int) {
        const int place = PlaceAround(rect, px, py);
        *write[size_t(place)][size_t(CellOf(around[size_t(place)], px, py))]++ = *from++;
    });
}

void Assembler::FinishPartsAround(int index) {
    // The frame's size, not the window's: the filter is clipped at the frame's edges only.
    const int w = layout_.width(), h = layout_.height();
    for (int place = 0; place < kNeighbourhood; ++place) {
        const int tile = TileAround(index, place % 3 - 1, place / 3 - 1);
        if (tile < 0 || !parts_[size_t(tile)]) continue;
        TileParts& parts = *parts_[size_t(tile)];
        const TileRect rect = layout_.Tile(tile);
        bool allFinished = true;
        for (int cell = 0; cell < kNeighbourhood; ++cell) {
            Part& part = parts.cells[size_t(cell)];
            if (!part.finished && cell != 4 && PartReady(tile, cell)) {
                size_t used = 0;
                WalkPart(rect, cell, part, [&](int px, int py, const auto& partialOf) {
                    Pixel(px, py) = CombinePartials(filter_, px, py, w, h, [&](int k) {
                        const Color* partial = partialOf(k);
                        RAYFARM_CHECK(partial != nullptr);  // every tile it needs is in
                        ++used;
                        return *partial;
                    });
                });
                RAYFARM_CHECK(used == part.partials.size());  // and sent what it takes
                part.finished = true;
                if (removal_ == Removal::kNever) std::vector<Color>().swap(part.partials);
            }
            allFinished = allFinished && (part.finished || cell == 4);
        }
        if (allFinished && removal_ == Removal::kNever) parts_[size_t(tile)].reset();
    }
}

void Assembler::Remove(int index) {
    RAYFARM_CHECK(index >= 0 && index < layout_.tileCount() && done_[size_t(index)]);
    RAYFARM_CHECK(removal_ == Removal::kAllowed);
    // The interior pixels stay until the tile comes again and overwrites them; the preview
    // shows the tile as pending meanwhile. Its sections must stop counting at once, and the
    // parts that took them are open again.
    for (int place = 0; place < kNeighbourhood; ++place) {
        const int tile = TileAround(index, place % 3 - 1, place / 3 - 1);
        if (tile < 0 || !parts_[size_t(tile)]) continue;
        for (Part& part : parts_[size_t(tile)]->cells) {
            int32_t& section = part.section[size_t(kNeighbourhood - 1 - place)];
            if (section < 0) continue;
            // It ends where the next section starts, or with the partials.
            int32_t end = int32_t(part.partials.size());
            for (const int32_t start : part.section) {
                if (start > section) end = std::min(end, start);
            }
            part.partials.erase(part.partials.begin() + section, part.partials.begin() + end);
            for (int32_t& start : part.section) {
                if (start > section) start -= end - section;
            }
            section = -1;
            part.finished = false;
        }
    }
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
    RAYFARM_CHECK(Complete() && !handedOver_);
    // Every band pixel was finished by the arrival of the last tile it draws from.
    for (const std::unique_ptr<TileParts>& parts : parts_) {
        if (!parts) continue;
        for (int cell = 0; cell < kNeighbourhood; ++cell) {
            RAYFARM_CHECK(cell == 4 || parts->cells[size_t(cell)].finished);
        }
    }
    std::vector<std::unique_ptr<TileParts>>().swap(parts_);
    handedOver_ = true;
    return std::move(image_);
}

image::Image Assembler::Preview(Color pending) const {
    RAYFARM_CHECK(!handedOver_);
    image::Image preview = image_;
    const int w = layout_.width(), h = layout_.height();
    const TileRect& window = layout_.window();
    for (int y = window.y0; y < window.y1; ++y) {
        for (int x = window.x0; x < window.x1; ++x) {
            if (!done_[size_t(layout_.TileIndexOf(x, y))]) {
                preview.at(x - window.x0, y - window.y0) = pending;
            }
        }
    }
    // A band pixel before all its neighbours arrive: an approximation from the partials at
    // hand (a finished one is in image_ already).
    for (int tile = 0; tile < layout_.tileCount(); ++tile) {
        if (!done_[size_t(tile)] || !parts_[size_t(tile)]) continue;
        const TileRect rect = layout_.Tile(tile);
        for (int cell = 0; cell < kNeighbourhood; ++cell) {
            const Part& part = parts_[size_t(tile)]->cells[size_t(cell)];
            if (cell == 4 || part.finished) continue;
            WalkPart(rect, cell, part, [&](int px, int py, const auto& partialOf) {
                Color sum(0.0f);
                for (int k = 0; k < kNeighbourhood; ++k) {
                    const int qx = px + NeighbourDx(k), qy = py + NeighbourDy(k);
                    if (qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
                    if (const Color* partial = partialOf(k)) sum += *partial;
                }
                preview.at(px - window.x0, py - window.y0) = sum / WeightSum(filter_, px, py, w, h);
            });
        }
    }
    return preview;
}

}  // namespace rayfarm::render
