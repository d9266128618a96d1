#pragma once

#include <nlohmann/json.hpp>

#include "common/render/settings.h"
#include "common/scene/scene.h"
#include "common/util/status.h"

namespace rayfarm::api {

// Render settings as JSON, keyed by the setting table's flag names (common/settings/
// setting_table.h): {"width": 640, "height": 480, "spp": 4, "seed": 0, "max-depth": 8,
// "light-samples": 1, "filter": "gaussian", "sigma": 0.5, "min-contribution": 0.001953125,
// "tile": 32, "crop": null}; "crop" is [x0, y0, x1, y1] (x1, y1 exclusive) or null for the whole
// frame; "adaptive", only when adaptive sampling is on, is {"noise-threshold": 0.004,
// "min-spp": 8, "max-spp": 256}. What the API's jobs carry and `rayfarm submit` sends.
nlohmann::json SettingsToJson(const render::RenderSettings& settings);

// The settings a JSON object asks for. A key that is absent takes the scene's value (for the
// five a scene may carry), else the table's default: the rule of `rayfarm render`, so a client
// that sends every key (as `rayfarm submit` does) gets exactly what it sent. "tile-size" is
// taken as another name of "tile". Errors name the key: not an object, an unknown key, a value
// of the wrong type, one outside the table's limits (the limits farm::FromProto holds a
// worker's settings to, which are checked too).
Expected<render::RenderSettings> SettingsFromJson(const nlohmann::json& json,
                                                  const scene::ImageSettings& scene = {});

}  // namespace rayfarm::api
