#pragma once

// The settings a study tries, and the families (knobs) they belong to.

#include <string>
#include <vector>

#include "common/render/settings.h"
#include "trade/trade_point.h"

namespace rayfarm::trade {

// The adaptive curve's points (render/adaptive_sampling.h): 2x2 grids, these noise thresholds,
// from 8 to 64 camera samples per pixel (beyond 64 an edge pixel, whose estimate stays high,
// costs more than it buys).
inline constexpr float kAdaptiveThresholds[] = {0.03f, 0.02f, 0.014f, 0.01f, 0.007f};
inline constexpr int kAdaptiveMinSpp = 8;
inline constexpr int kAdaptiveMaxSpp = 64;

// The settings to try, each a point not yet measured, cheapest first so that a budget cuts the
// costly end of each sweep. One knob at a time from `base`, plus a grid of the two knobs that
// interact (camera samples and shadow rays), since the best use of a time budget mixes them,
// and adaptive sampling at each of kAdaptiveThresholds.
// The sweeps of camera samples go up to `maxSpp` per axis (the depth sweep stays at 4x4), depth
// limits up to min(8, `maxDepth`); a setting two sweeps share is planned once, in the first.
std::vector<TradePoint> PlanSweep(const render::RenderSettings& base, int maxSpp, int maxDepth);

// The short name `rayfarm trade --curves` gives a family: "spp", "light", "depth", "box",
// "grid" or "adaptive" (the family's own name for one it does not know).
std::string CurveOf(const std::string& family);

// The curve names CurveOf gives, in plan order.
inline constexpr const char* kCurves[] = {"spp", "light", "depth", "box", "grid", "adaptive"};

// The families of `points` in the order they first appear (the plot's key).
std::vector<std::string> FamiliesInOrder(const std::vector<TradePoint>& points);

}  // namespace rayfarm::trade
