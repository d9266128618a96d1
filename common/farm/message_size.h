#pragma once

#include <cstdint>

#include "common/render/settings.h"

namespace rayfarm::farm {

// Room for everything of a worker's message besides a tile's colours: the key, ray counts and
// timings of a result, a hello's host name, a failure's text. Ample: they are a few hundred
// bytes; a bigger one is a broken or hostile peer.
inline constexpr int64_t kWorkerMessageOverheadBytes = 64 << 10;

// The largest message an honest worker sends in a render of `settings`: the result of the
// frame's largest tile. The coordinator's socket drops any bigger frame (ZMQ_MAXMSGSIZE) before
// reading it, so a peer that announces a huge frame and stalls cannot make it hold more.
// (Workers take bundles, whose size no rule bounds; their sockets keep net::kMaxMessageBytes.)
int64_t LargestWorkerMessageBytes(const render::RenderSettings& settings);

}  // namespace rayfarm::farm
