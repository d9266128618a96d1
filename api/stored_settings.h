#pragma once

#include <string>

#include "common/render/settings.h"
#include "common/util/status.h"

namespace rayfarm::api {

// A job's settings as the JobStore keeps them (the encoding the service's loop reads too):
// proto::RenderSettings of farm::ToProto, serialized.
std::string EncodeStoredSettings(const render::RenderSettings& settings);
// Errors: bytes that are not a RenderSettings message, or settings farm::FromProto refuses.
Expected<render::RenderSettings> DecodeStoredSettings(const std::string& bytes);

}  // namespace rayfarm::api
