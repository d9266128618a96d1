#pragma once

// What the study tells a person: every setting as CSV, and the front with the cheapest setting
// reaching a target as text for the terminal. Pure functions of the measured points.

#include <optional>
#include <string>
#include <vector>

#include "trade/trade_point.h"

namespace rayfarm::trade {

// One row per point with a header; the `pareto` column marks the front (docs/trade.md).
std::string TradeCsv(const std::vector<TradePoint>& points);

// The front as an aligned table, one line per setting with its time, rays, RMSE, PSNR and SSIM.
std::string TradeTable(const std::vector<TradePoint>& points);

// The closing text: the front's table, AdaptiveAgainstUniform, and with a target the cheapest
// setting reaching it as flags for `rayfarm render` (or that none does).
std::string FrontSummary(const std::vector<TradePoint>& points, std::optional<double> targetPsnr);

// The question of adaptive sampling, in one line: the fastest adaptive setting that
// reaches the PSNR of the uniform 4x4 grid (one light sample, Gaussian), and how much less time
// it takes; or that none does. Empty without both kinds of point.
std::string AdaptiveAgainstUniform(const std::vector<TradePoint>& points);

}  // namespace rayfarm::trade
