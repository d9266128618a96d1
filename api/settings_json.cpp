#include "api/settings_json.h"

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>

#include "common/farm/convert.h"
#include "common/farm/peer_text.h"
#include "common/settings/setting_table.h"
#include "proto/rayfarm.pb.h"

namespace rayfarm::api {
namespace {

constexpr const char* kTileSizeAlias = "tile-size";

Status KeyError(std::string_view key, const std::string& why) {
    return Status::Error("settings: \"" + farm::PeerText(key) + "\" " + why);
}

// An integer setting: the JSON value when the key is there, else `fallback`.
Expected<int> IntegerSetting(const nlohmann::json& json, const settings::Setting<int>& setting,
                             const char* key, int fallback) {
    auto it = json.find(key);
    if (it == json.end()) return fallback;
    if (!it->is_number_integer()) return KeyError(key, "must be an integer");
    // An integer JSON number is int64 or uint64; anything above int64 is out of every range.
    const bool fits = !(it->is_number_unsigned() && it->get<uint64_t>() > uint64_t(setting.max)) &&
                      it->get<int64_t>() >= setting.min && it->get<int64_t>() <= setting.max;
    if (!fits) {
        return KeyError(key, "= " + it->dump() + " is outside " + std::to_string(setting.min) +
                                 ".." + std::to_string(setting.max));
    }
    return int(it->get<int64_t>());
}

Expected<float> FloatSetting(const nlohmann::json& json, const settings::Setting<float>& setting,
                             float fallback) {
    auto it = json.find(setting.flag);
    if (it == json.end()) return fallback;
    if (!it->is_number()) return KeyError(setting.flag, "must be a number");
    const float value = it->get<float>();
    if (!setting.Admits(value)) {
        return KeyError(setting.flag, "= " + it->dump() + " is outside " +
                                          std::to_string(setting.min) + ".." +
                                          std::to_string(setting.max));
    }
    return value;
}

// The seed is 64 bits, more than a JavaScript number holds exactly: a decimal string is taken
// too.
Expected<uint64_t> SeedSetting(const nlohmann::json& json) {
    auto it = json.find(settings::kSeed.flag);
    if (it == json.end()) return settings::kSeed.byDefault;
    if (it->is_number_unsigned()) return it->get<uint64_t>();
    if (it->is_string()) {
        const std::string& text = it->get_ref<const std::string&>();
        if (!text.empty() && text.size() <= 20 &&
            text.find_first_not_of("0123456789") == std::string::npos) {
            errno = 0;
            char* end = nullptr;
            const unsigned long long value = std::strtoull(text.c_str(), &end, 10);
            if (errno == 0 && *end == '\0') return uint64_t(value);
        }
    }
    return KeyError(settings::kSeed.flag,
                    "must be an integer from 0 to 18446744073709551615 (or its decimal string)");
}

bool IsKnownKey(const std::string& key) {
    for (const settings::Setting<int>* s : settings::kIntegerSettings) {
        if (key == s->flag) return true;
    }
    for (const settings::Setting<float>* s : settings::kFloatSettings) {
        if (key == s->flag) return true;
    }
    return key == settings::kSeed.flag || key == settings::kFilter.flag ||
           key == settings::kCrop.flag || key == settings::kAdaptive.flag || key == kTileSizeAlias;
}

// {"noise-threshold": T, "min-spp": N, "max-spp": M} (each key optional, the table's default
// when absent), or null or absent for uniform sampling.
Expected<std::optional<render::AdaptiveSampling>> AdaptiveSetting(const nlohmann::json& json) {
    auto it = json.find(settings::kAdaptive.flag);
    if (it == json.end() || it->is_null()) return std::optional<render::AdaptiveSampling>();
    if (!it->is_object()) {
        return KeyError(settings::kAdaptive.flag,
                        "must be an object of noise-threshold, min-spp and max-spp, or null");
    }
    for (const auto& [key, value] : it->items()) {
        if (key != settings::kNoiseThreshold.flag && key != settings::kMinSpp.flag &&
            key != settings::kMaxSpp.flag) {
            return KeyError(key,
                            "is not an adaptive sampling setting (noise-threshold, "
                            "min-spp, max-spp)");
        }
    }
    render::AdaptiveSampling adaptive;
    Expected<float> threshold =
        FloatSetting(*it, settings::kNoiseThreshold, adaptive.noiseThreshold);
    if (!threshold.ok()) return threshold.status();
    Expected<int> minSpp =
        IntegerSetting(*it, settings::kMinSpp, settings::kMinSpp.flag, adaptive.minSpp);
    if (!minSpp.ok()) return minSpp.status();
    Expected<int> maxSpp =
        IntegerSetting(*it, settings::kMaxSpp, settings::kMaxSpp.flag, adaptive.maxSpp);
    if (!maxSpp.ok()) return maxSpp.status();
    adaptive.noiseThreshold = *threshold;
    adaptive.minSpp = *minSpp;
    adaptive.maxSpp = *maxSpp;
    return std::optional(adaptive);
}

// [x0, y0, x1, y1] or null (the whole frame); the frame's bounds are FromProto's check.
Expected<std::optional<render::CropWindow>> CropSetting(const nlohmann::json& json) {
    auto it = json.find(settings::kCrop.flag);
    if (it == json.end() || it->is_null()) return std::optional<render::CropWindow>();
    const Status refused =
        KeyError(settings::kCrop.flag, "must be [x0, y0, x1, y1] (x1 and y1 exclusive) or null");
    if (!it->is_array() || it->size() != 4) return refused;
    int corners[4];
    for (size_t i = 0; i < 4; ++i) {
        const nlohmann::json& v = (*it)[i];
        if (!v.is_number_integer() ||
            (v.is_number_unsigned() && v.get<uint64_t>() > uint64_t(settings::kWidth.max)) ||
            v.get<int64_t>() < 0 || v.get<int64_t>() > settings::kWidth.max) {
            return refused;
        }
        corners[i] = int(v.get<int64_t>());
    }
    return std::optional(render::CropWindow{corners[0], corners[1], corners[2], corners[3]});
}

}  // namespace

nlohmann::json SettingsToJson(const render::RenderSettings& s) {
    nlohmann::json json = nlohmann::json::object();
    json[settings::kWidth.flag] = s.width;
    json[settings::kHeight.flag] = s.height;
    json[settings::kSamplesPerAxis.flag] = s.samplesPerAxis;
    json[settings::kSeed.flag] = s.seed;
    json[settings::kMaxDepth.flag] = s.maxDepth;
    json[settings::kLightSamples.flag] = s.lightSamples;
    json[settings::kFilter.flag] =
        settings::kFilter.names[s.filter == render::FilterKind::kBox ? 1 : 0];
    json[settings::kFilterSigma.flag] = s.filterSigma;
    json[settings::kMinContribution.flag] = s.minContribution;
    json[settings::kTileSize.flag] = s.tileSize;
    json[settings::kCrop.flag] =
        s.crop ? nlohmann::json{s.crop->x0, s.crop->y0, s.crop->x1, s.crop->y1} : nlohmann::json();
    // Absent when off, so a uniform job's JSON is what it was before adaptive sampling.
    if (s.adaptive) {
        json[settings::kAdaptive.flag] = {
            {settings::kNoiseThreshold.flag, s.adaptive->noiseThreshold},
            {settings::kMinSpp.flag, s.adaptive->minSpp},
            {settings::kMaxSpp.flag, s.adaptive->maxSpp}};
    }
    return json;
}

Expected<render::RenderSettings> SettingsFromJson(const nlohmann::json& json,
                                                  const scene::ImageSettings& scene) {
    if (!json.is_object()) return Status::Error("settings: must be a JSON object");
    for (const auto& [key, value] : json.items()) {
        if (!IsKnownKey(key)) {
            return KeyError(key,
                            "is not a render setting (width, height, spp, seed, max-depth, "
                            "light-samples, filter, sigma, min-contribution, tile, crop, "
                            "adaptive)");
        }
    }
    if (json.contains(settings::kTileSize.flag) && json.contains(kTileSizeAlias)) {
        return KeyError(kTileSizeAlias, "and \"tile\" name the same setting: give one");
    }
    render::RenderSettings s;  // the table's defaults
    Expected<int> width = IntegerSetting(json, settings::kWidth, settings::kWidth.flag,
                                         scene.width.value_or(s.width));
    if (!width.ok()) return width.status();
    Expected<int> height = IntegerSetting(json, settings::kHeight, settings::kHeight.flag,
                                          scene.height.value_or(s.height));
    if (!height.ok()) return height.status();
    Expected<int> spp =
        IntegerSetting(json, settings::kSamplesPerAxis, settings::kSamplesPerAxis.flag,
                       scene.samples.value_or(s.samplesPerAxis));
    if (!spp.ok()) return spp.status();
    Expected<int> maxDepth = IntegerSetting(json, settings::kMaxDepth, settings::kMaxDepth.flag,
                                            scene.maxDepth.value_or(s.maxDepth));
    if (!maxDepth.ok()) return maxDepth.status();
    Expected<int> lightSamples =
        IntegerSetting(json, settings::kLightSamples, settings::kLightSamples.flag,
                       scene.lightSamples.value_or(s.lightSamples));
    if (!lightSamples.ok()) return lightSamples.status();
    const char* tileKey = json.contains(kTileSizeAlias) ? kTileSizeAlias : settings::kTileSize.flag;
    Expected<int> tile = IntegerSetting(json, settings::kTileSize, tileKey, s.tileSize);
    if (!tile.ok()) return tile.status();
    Expected<uint64_t> seed = SeedSetting(json);
    if (!seed.ok()) return seed.status();
    Expected<float> sigma = FloatSetting(json, settings::kFilterSigma, s.filterSigma);
    if (!sigma.ok()) return sigma.status();
    Expected<float> minContribution =
        FloatSetting(json, settings::kMinContribution, s.minContribution);
    if (!minContribution.ok()) return minContribution.status();
    Expected<std::optional<render::CropWindow>> crop = CropSetting(json);
    if (!crop.ok()) return crop.status();
    Expected<std::optional<render::AdaptiveSampling>> adaptive = AdaptiveSetting(json);
    if (!adaptive.ok()) return adaptive.status();
    if (auto it = json.find(settings::kFilter.flag); it != json.end()) {
        const bool known = it->is_string() &&
                           (*it == settings::kFilter.names[0] || *it == settings::kFilter.names[1]);
        if (!known) return KeyError(settings::kFilter.flag, "must be \"gaussian\" or \"box\"");
        s.filter = *it == settings::kFilter.names[1] ? render::FilterKind::kBox
                                                     : render::FilterKind::kGaussian;
    }
    s.width = *width;
    s.height = *height;
    s.samplesPerAxis = *spp;
    s.maxDepth = *maxDepth;
    s.lightSamples = *lightSamples;
    s.tileSize = *tile;
    s.seed = *seed;
    s.filterSigma = *sigma;
    s.minContribution = *minContribution;
    s.crop = *crop;
    s.adaptive = *adaptive;
    // The wire's own check, so the API never stores settings a worker would refuse.
    proto::RenderSettings wire;
    farm::ToProto(s, &wire);
    return farm::FromProto(wire);
}

}  // namespace rayfarm::api
