#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/render/settings.h"
#include "common/scene/scene.h"
#include "common/settings/setting_table.h"
#include "common/util/status.h"

namespace rayfarm::cli {

// The render settings as the command line gives them. The five a scene file may carry are
// optional: unset, the scene's value (else the table's default) counts.
struct RenderSettingFlags {
    std::optional<int> width, height, spp, maxDepth, lightSamples;
    uint64_t seed = settings::kSeed.byDefault;
    int tile = settings::kTileSize.byDefault;
    std::string filter = settings::kFilter.byDefault;
    float sigma = settings::kFilterSigma.byDefault;
    float minContribution = settings::kMinContribution.byDefault;
    std::optional<render::CropWindow> crop;  // --crop X0,Y0,X1,Y1, already parsed
    bool adaptive = false;                   // --adaptive, and what it reads
    float noiseThreshold = settings::kNoiseThreshold.byDefault;
    int minSpp = settings::kMinSpp.byDefault;
    int maxSpp = settings::kMaxSpp.byDefault;
};

// Adds one flag per render setting to `cmd`, each with the table's name, help and limits
// (common/settings/setting_table.h), so the command line refuses exactly what the SDL parser
// and the farm's wire check refuse. CLI11 words the refusal ("--light-samples: Value 300 not
// in range 1 to 256").
void AddRenderSettingFlags(CLI::App& cmd, RenderSettingFlags& flags);

// The settings to render with: a flag given wins over the scene's value, which wins over the
// table's default.
render::RenderSettings MergeSettings(const RenderSettingFlags& flags,
                                     const scene::ImageSettings& scene);

// What MergeSettings cannot check alone because the scene may set the frame's size: a crop
// must lie inside the merged frame. Ok, or the error to print (it names --crop).
Status CheckMergedSettings(const render::RenderSettings& settings);

// `count` whole numbers 0 or more separated by commas, as --crop and --pixel take them
// ("3,4"), or nothing when the text is not that.
std::optional<std::vector<int>> ParseWholeNumbers(std::string_view text, size_t count);

}  // namespace rayfarm::cli
