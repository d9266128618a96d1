#pragma once

#include <vector>

namespace rayfarm::render {

// The order in which a frame's tiles are handed out (to local threads and to farm workers):
// each tile index once, so that every prefix of the order is spread evenly over the frame.
// The first few tiles fall in the frame's halves, then its quarters, and later ones fill in
// between, coarse to fine (on a power-of-two grid, a 2-D bit-reversal order).
//
// Why not row by row: the tiles done so far are then a fair sample of the frame, so "tiles
// done / tiles" estimates the fraction of the *work* done and the ETA holds from the start (in
// row order a sky at the top finishes first and the ETA says seconds for minutes of work), and
// the preview shows the whole frame early. The image does not depend on the order: tiles are
// assembled by index.
std::vector<int> SpreadTileOrder(int tilesX, int tilesY);

}  // namespace rayfarm::render
