#pragma once

// What one setting costs (wall time, rays) and buys (RMSE, PSNR, SSIM against the reference).

#include <vector>

#include "common/image/image.h"
#include "common/render/world.h"
#include "common/util/status.h"
#include "trade/trade_point.h"

namespace rayfarm::trade {

// The median of `values` (the mean of the two middle ones for an even count); 0 for none.
double Median(std::vector<double> values);

// `planned` rendered at least `repetitions` times on `threads` threads, and more while the
// renders are short (WantsAnotherRepetition): its time is the median of the renders' (one
// render is a noisy clock), its image the first (every render gives the same bytes), compared
// with `reference`. Error: the images cannot be compared (their sizes differ).
Expected<TradePoint> Measure(const TradePoint& planned, const render::World& world,
                             const image::Image& reference, int threads, int repetitions);

}  // namespace rayfarm::trade
