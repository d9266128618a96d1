#include "trade/sweep_plan.h"

#include <algorithm>

namespace rayfarm::trade {
namespace {

// Cost estimate: camera samples times (one eye ray + the shadow rays of a soft light), a little
// more for each bounce allowed.
double EstimatedCost(const render::RenderSettings& s) {
    const double n = s.samplesPerAxis;
    return n * n * (1.0 + s.lightSamples) * (1.0 + 0.1 * s.maxDepth);
}

}  // namespace

std::vector<TradePoint> PlanSweep(const render::RenderSettings& base, int maxSpp, int maxDepth) {
    std::vector<TradePoint> plan;
    auto add = [&](const std::string& family, int spp, int lightSamples, int depth,
                   render::FilterKind filter) {
        TradePoint p;
        p.family = family;
        p.settings = base;
        p.settings.samplesPerAxis = spp;
        p.settings.lightSamples = lightSamples;
        p.settings.maxDepth = depth;
        p.settings.filter = filter;
        for (const TradePoint& q : plan) {
            if (q.settings.Describe() == p.settings.Describe()) return;  // already planned
        }
        plan.push_back(p);
    };
    const auto gaussian = render::FilterKind::kGaussian, box = render::FilterKind::kBox;
    const int depth = std::min(8, maxDepth);
    for (int n = 1; n <= maxSpp; ++n) {
        add("spp (= gloss/translucency samples)", n, 1, depth, gaussian);
    }
    for (int l = 1; l <= 8; ++l) add("light samples", 2, l, depth, gaussian);
    for (int d = 1; d <= depth; ++d) add("depth limit", 4, 2, d, gaussian);
    for (int n = 1; n <= maxSpp; n *= 2) add("box filter", n, 2, depth, box);
    for (int n = 1; n <= maxSpp; n *= 2) {
        for (int l = 1; l <= 8; l *= 2) add("spp x light samples", n, l, depth, gaussian);
    }
    std::stable_sort(plan.begin(), plan.end(), [](const TradePoint& a, const TradePoint& b) {
        return EstimatedCost(a.settings) < EstimatedCost(b.settings);
    });
    return plan;
}

std::vector<std::string> FamiliesInOrder(const std::vector<TradePoint>& points) {
    std::vector<std::string> families;
    for (const TradePoint& p : points) {
        if (std::find(families.begin(), families.end(), p.family) == families.end()) {
            families.push_back(p.family);
        }
    }
    return families;
}

}  // namespace rayfarm::trade
