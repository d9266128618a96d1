#pragma once

// The settings worth paying for: those no other setting measured beats in both time and error.

#include <cstddef>
#include <optional>
#include <vector>

#include "trade/trade_point.h"

namespace rayfarm::trade {

// Indices of the points no other point dominates (as fast or faster and as accurate or more),
// in order of increasing time and so of decreasing RMSE. A point must cut the RMSE of every
// faster point by at least `minGain` (1%) to join: settings that only buy noise-level gains
// are not a trade worth drawing.
std::vector<size_t> ParetoFront(const std::vector<TradePoint>& points, double minGain = 0.01);

// The fastest point whose PSNR reaches `targetPsnr`, if any. It is on the front (minGain 0):
// a faster point as accurate would dominate it. Taking it from the front also makes a lesser
// setting with the same image stand for its redundant twins.
std::optional<size_t> CheapestReaching(const std::vector<TradePoint>& points, double targetPsnr);

}  // namespace rayfarm::trade
