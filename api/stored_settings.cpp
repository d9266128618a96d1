#include "api/stored_settings.h"

#include "common/farm/convert.h"
#include "proto/rayfarm.pb.h"

namespace rayfarm::api {

std::string EncodeStoredSettings(const render::RenderSettings& settings) {
    proto::RenderSettings wire;
    farm::ToProto(settings, &wire);
    return wire.SerializeAsString();
}

Expected<render::RenderSettings> DecodeStoredSettings(const std::string& bytes) {
    proto::RenderSettings wire;
    if (!wire.ParseFromString(bytes)) {
        return Status::Error("the job's stored settings are not a RenderSettings message");
    }
    return farm::FromProto(wire);
}

}  // namespace rayfarm::api
