#pragma once

#include <cstdint>
#include <string>

#include "common/render/settings.h"

namespace rayfarm::trade {

// One setting tried, and what it cost and bought.
struct TradePoint {
    std::string family;  // the knob swept: "spp", "light-samples", "depth", "filter", "grid"
    render::RenderSettings settings;
    double seconds = 0;   // wall time, median of the repetitions
    int repetitions = 0;  // how many renders that median is of
    uint64_t rays = 0;
    uint64_t cameraRays = 0;  // camera samples traced: what adaptive sampling chose to spend
    double rmse = 0, psnr = 0, ssim = 0;
};

// "4x4 L2 d8" (NxN camera samples, light samples, depth limit), " box" added for the box filter
// and " adaptive T" for adaptive sampling at noise threshold T.
std::string ShortLabel(const render::RenderSettings& settings);

// Camera samples per pixel, the mean of what adaptive sampling chose: what the CSV reports.
double SamplesPerPixel(const TradePoint& point);

// The filter as `rayfarm render --filter` names it: "gaussian" or "box".
const char* FilterName(render::FilterKind filter);

}  // namespace rayfarm::trade
