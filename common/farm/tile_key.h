#pragma once

#include <compare>
#include <cstdint>
#include <string>

#include "proto/rayfarm.pb.h"

namespace rayfarm::farm {

// One copy of one tile of one render. The attempt number, unique within the tile, is what
// fences results: a copy the coordinator no longer waits for (cancelled, timed out, from a
// dead connection, of another render) has a key it does not hold, and its result is dropped.
struct TileKey {
    uint64_t renderId = 0;
    int tileIndex = 0;
    int attempt = 0;

    // clang-tidy 14 takes the 0 its own defaulted <=> compares against for a null pointer,
    // hence the NOLINT.
    auto operator<=>(const TileKey&) const = default;  // NOLINT(modernize-use-nullptr)
};

void ToProto(const TileKey& key, proto::TileKey* out);
// No validation: a key is checked against the coordinator's book, not against limits.
TileKey FromProto(const proto::TileKey& in);

// The low 32 bits of a render id in hex ("0badcafe"): enough to tell renders apart in logs.
std::string ShortRenderId(uint64_t renderId);
// "render 0badcafe tile 7 attempt 2", for log lines.
std::string Describe(const TileKey& key);

// Why a copy of a tile comes back without pixels.
enum class TileFailure {
    kTile,       // this copy failed; another worker may succeed
    kBundle,     // the scene bundle cannot be loaded: no worker can do better
    kCancelled,  // the answer to a CancelTile: dropped, not failed
};

// The one way a TileFailed is built, by the worker and by the coordinator alike.
proto::Envelope TileFailedMessage(const TileKey& key, const std::string& message, TileFailure kind);

}  // namespace rayfarm::farm
