#pragma once

// The settings a study tries, and the families (knobs) they belong to.

#include <string>
#include <vector>

#include "common/render/settings.h"
#include "trade/trade_point.h"

namespace rayfarm::trade {

// The settings to try, each a point not yet measured, cheapest first so that a budget cuts the
// costly end of each sweep. One knob at a time from `base`, plus a grid of the two knobs that
// interact (camera samples and shadow rays), since the best use of a time budget mixes them.
// The sweeps of camera samples go up to `maxSpp` per axis (the depth sweep stays at 4x4), depth
// limits up to min(8, `maxDepth`); a setting two sweeps share is planned once, in the first.
std::vector<TradePoint> PlanSweep(const render::RenderSettings& base, int maxSpp, int maxDepth);

// The families of `points` in the order they first appear (the plot's key).
std::vector<std::string> FamiliesInOrder(const std::vector<TradePoint>& points);

}  // namespace rayfarm::trade
