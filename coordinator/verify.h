#pragma once

#include <cstdint>
#include <vector>

#include "common/render/tile.h"

namespace rayfarm::coordinator {

// Exact verification (`rayfarm render --verify F`): an image is a pure function of the scene,
// the settings and the tile, so a tile rendered twice, by anyone, is the same bytes. A second
// opinion of a tile proves the first, or catches a lie that ResultCheck cannot see (plausible
// pixels that are simply not the scene's).

// Which tiles a render verifies: ceil(fraction x tileCount) of them (none for 0, all for 1),
// chosen by a hash of (seed, tile index) alone. The same render verifies the same tiles
// whatever its workers do, and a worker cannot tell from a job whether it will be checked
// (the job carries no such mark, and the choice is not its to know ahead).
std::vector<bool> TilesToVerify(uint64_t seed, int tileCount, double fraction);

// True when both results carry the same bytes: tile, rectangle, every interior pixel and
// border partial bit for bit (a NaN equals only the very same NaN), and the ray counts.
// Render seconds differ between machines and are not compared.
bool SameTileBytes(const render::TileResult& a, const render::TileResult& b);

}  // namespace rayfarm::coordinator
