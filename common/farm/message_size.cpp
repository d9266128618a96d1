#include "common/farm/message_size.h"

#include "common/render/tile_renderer.h"

namespace rayfarm::farm {

int64_t LargestWorkerMessageBytes(const render::RenderSettings& settings) {
    // A result ships its colours packed, 12 bytes each (PackColors): resultBytes exactly.
    return int64_t(render::TileMemoryOf(settings).resultBytes) + kWorkerMessageOverheadBytes;
}

}  // namespace rayfarm::farm
