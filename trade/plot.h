#pragma once

// The plot of error against time (docs/trade.md): gnuplot's data and script, and drawing it.

#include <string>
#include <vector>

#include "common/util/status.h"
#include "trade/trade_point.h"

namespace rayfarm::trade {

// Gnuplot data: one block per family (the points), then one block for the front, blocks
// separated by two blank lines so that `index` picks them.
std::string GnuplotData(const std::vector<TradePoint>& points,
                        const std::vector<std::string>& families);

// Error against time on log axes: every setting a point coloured by the knob it sweeps, the
// Pareto front a line with each of its settings labelled to its right (the ranges leave room).
std::string GnuplotScript(const std::string& dataPath, const std::string& pngPath,
                          const std::string& title, const std::vector<std::string>& families,
                          const std::vector<TradePoint>& points);

// Runs `gnuplot script` without a shell. An error says gnuplot is missing (and how to install
// it) or that it failed on the script.
[[nodiscard]] Status RunGnuplot(const std::string& scriptPath);

}  // namespace rayfarm::trade
