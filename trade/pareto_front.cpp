#include "trade/pareto_front.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace rayfarm::trade {
namespace {

// Whether `b` asks for no more work than `a` in every knob and less in one, on the same samples.
bool AsksForLess(const render::RenderSettings& b, const render::RenderSettings& a) {
    return b.samplesPerAxis == a.samplesPerAxis && b.filter == a.filter &&
           b.lightSamples <= a.lightSamples && b.maxDepth <= a.maxDepth &&
           (b.lightSamples < a.lightSamples || b.maxDepth < a.maxDepth);
}

// A setting whose image is bit for bit that of a setting asking for less (more light samples
// under point lights, a depth limit never reached) costs the same work; its time differs only
// by noise, so only the lesser setting may stand for it.
bool Redundant(const std::vector<TradePoint>& points, size_t i) {
    for (size_t j = 0; j < points.size(); ++j) {
        if (j == i || points[j].rmse != points[i].rmse) continue;
        if (AsksForLess(points[j].settings, points[i].settings)) return true;
    }
    return false;
}

}  // namespace

std::vector<size_t> ParetoFront(const std::vector<TradePoint>& points, double minGain) {
    std::vector<size_t> order(points.size());
    std::iota(order.begin(), order.end(), size_t(0));
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        if (points[a].seconds != points[b].seconds) return points[a].seconds < points[b].seconds;
        return points[a].rmse < points[b].rmse;
    });
    std::vector<size_t> front;
    double bestRmse = INFINITY;
    for (size_t i : order) {
        if (Redundant(points, i)) continue;
        // Sorted by time, a point is on the front iff it beats every faster point's error.
        if (points[i].rmse < bestRmse * (1.0 - minGain)) {
            front.push_back(i);
            bestRmse = points[i].rmse;
        }
    }
    return front;
}

std::optional<size_t> CheapestReaching(const std::vector<TradePoint>& points, double targetPsnr) {
    for (size_t i : ParetoFront(points, 0.0)) {
        if (points[i].psnr >= targetPsnr) return i;
    }
    return std::nullopt;
}

}  // namespace rayfarm::trade
