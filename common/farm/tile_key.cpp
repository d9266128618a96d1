#include "common/farm/tile_key.h"

#include <cstdio>

namespace rayfarm::farm {

void ToProto(const TileKey& key, proto::TileKey* out) {
    out->set_render_id(key.renderId);
    out->set_tile_index(key.tileIndex);
    out->set_attempt(key.attempt);
}

TileKey FromProto(const proto::TileKey& in) {
    return TileKey{in.render_id(), in.tile_index(), in.attempt()};
}

std::string ShortRenderId(uint64_t renderId) {
    char text[16];
    std::snprintf(text, sizeof text, "%08llx",
                  static_cast<unsigned long long>(renderId & 0xffffffffull));
    return text;
}

std::string Describe(const TileKey& key) {
    return "render " + ShortRenderId(key.renderId) + " tile " + std::to_string(key.tileIndex) +
           " attempt " + std::to_string(key.attempt);
}

proto::Envelope TileFailedMessage(const TileKey& key, const std::string& message,
                                  TileFailure kind) {
    proto::Envelope envelope;
    proto::TileFailed* failed = envelope.mutable_tile_failed();
    ToProto(key, failed->mutable_key());
    failed->set_message(message);
    failed->set_bundle_error(kind == TileFailure::kBundle);
    failed->set_cancelled(kind == TileFailure::kCancelled);
    return envelope;
}

}  // namespace rayfarm::farm
