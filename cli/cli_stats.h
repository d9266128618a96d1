#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "common/render/geometry.h"
#include "common/render/settings.h"
#include "common/render/tile.h"
#include "common/scene/scene_counts.h"

namespace rayfarm::cli {

// What a render reports when it ends: printed as a summary and written with --stats as JSON.
// clang-tidy 14 flags every struct with a nlohmann::json member (the library's noexcept moves
// hold throws it cannot rule out), hence the NOLINT.
struct RenderReport {  // NOLINT(bugprone-exception-escape)
    std::string scene;
    std::string output;
    render::RenderSettings settings;
    int threads = 0;
    int tiles = 0;
    double seconds = 0;       // rendering only
    double setupSeconds = 0;  // parsing, and here textures and BVH too
    render::RayCounts rays;
    // A render in this process: the world it built. A farm render builds no world here (the
    // workers do): it counts the scene it parsed instead.
    std::optional<render::GeometryStats> geometry;
    std::optional<scene::SceneCounts> sceneCounts;
    nlohmann::json farm;  // null for a single-process render
};

nlohmann::json ToJson(const RenderReport& report);
std::string FormatSummary(const RenderReport& report);

}  // namespace rayfarm::cli
