#pragma once

#include <string>
#include <vector>

#include "common/farm/bundle.h"
#include "common/farm/tile_key.h"
#include "common/geometry/vec.h"
#include "common/render/settings.h"
#include "common/render/tile.h"
#include "common/util/status.h"
#include "proto/rayfarm.pb.h"

namespace rayfarm::farm {

// Conversions between the wire messages and the render types. Every *FromProto validates what
// a peer sent, so a malformed message becomes a Status naming the problem instead of tripping
// a CHECK deep in the renderer.

void ToProto(const render::RenderSettings& settings, proto::RenderSettings* out);
// Errors name the first field out of range (sizes, sample counts and depths are bounded so a
// hostile job cannot make a worker allocate without limit).
Expected<render::RenderSettings> FromProto(const proto::RenderSettings& in);
// True when both describe the same image bytes (all fields equal, floats bit for bit).
bool SameSettings(const render::RenderSettings& a, const render::RenderSettings& b);

void ToProto(const render::RayCounts& rays, proto::RayCounts* out);
render::RayCounts FromProto(const proto::RayCounts& in);

// Colours as packed little-endian float32 RGB triples: 12 bytes a colour, bit-exact (NaNs and
// signed zeros included), whatever the host's byte order.
std::string PackColors(const std::vector<Color>& colors);
// Errors when the byte count is not a multiple of 12.
Status UnpackColors(const std::string& bytes, std::vector<Color>* out);

// `key` names the copy the pixels answer (key.tileIndex == result.tileIndex).
void ToProto(const render::TileResult& result, const TileKey& key, proto::TileResult* out);
// Errors on malformed pixel payloads; shape checks against the layout are the Assembler's.
Expected<render::TileResult> FromProto(const proto::TileResult& in);

// `hash` is BundleHash(bundle), passed in because the sender computes it once.
void ToProto(const SceneBundle& bundle, const std::string& hash, proto::Bundle* out);
// Errors on duplicate file names, a main file missing from the files, or content that does
// not match the announced hash.
Expected<SceneBundle> FromProto(const proto::Bundle& in);

}  // namespace rayfarm::farm
