#include "trade/sweep_plan.h"

#include <algorithm>
#include <optional>
#include <utility>

namespace rayfarm::trade {
namespace {

constexpr const char* kSppFamily = "spp (= gloss/translucency samples)";
constexpr const char* kLightFamily = "light samples";
constexpr const char* kDepthFamily = "depth limit";
constexpr const char* kBoxFamily = "box filter";
constexpr const char* kGridFamily = "spp x light samples";
constexpr const char* kAdaptiveFamily = "adaptive (2x2 grids)";

// Cost estimate: camera samples times (one eye ray + the shadow rays of a soft light), a little
// more for each bounce allowed.
double EstimatedCost(const render::RenderSettings& s) {
    const double n = s.samplesPerAxis;
    const double uniform = n * n * (1.0 + s.lightSamples) * (1.0 + 0.1 * s.maxDepth);
    if (!s.adaptive) return uniform;
    // Passes grow as the square of the noise asked to go; a guess that orders the sweep.
    const double passes = 2.0 + 0.02 / std::max(s.adaptive->noiseThreshold, 1e-4f);
    return uniform * passes;
}

}  // namespace

std::vector<TradePoint> PlanSweep(const render::RenderSettings& base, int maxSpp, int maxDepth) {
    std::vector<TradePoint> plan;
    auto add = [&](const std::string& family, int spp, int lightSamples, int depth,
                   render::FilterKind filter,
                   std::optional<render::AdaptiveSampling> adaptive = std::nullopt) {
        TradePoint p;
        p.family = family;
        p.settings = base;
        p.settings.samplesPerAxis = spp;
        p.settings.lightSamples = lightSamples;
        p.settings.maxDepth = depth;
        p.settings.filter = filter;
        p.settings.adaptive = adaptive;
        for (const TradePoint& q : plan) {
            if (q.settings.Describe() == p.settings.Describe()) return;  // already planned
        }
        plan.push_back(p);
    };
    const auto gaussian = render::FilterKind::kGaussian, box = render::FilterKind::kBox;
    const int depth = std::min(8, maxDepth);
    for (int n = 1; n <= maxSpp; ++n) {
        add(kSppFamily, n, 1, depth, gaussian);
    }
    for (int l = 1; l <= 8; ++l) add(kLightFamily, 2, l, depth, gaussian);
    for (int d = 1; d <= depth; ++d) add(kDepthFamily, 4, 2, d, gaussian);
    for (int n = 1; n <= maxSpp; n *= 2) add(kBoxFamily, n, 2, depth, box);
    for (int n = 1; n <= maxSpp; n *= 2) {
        for (int l = 1; l <= 8; l *= 2) add(kGridFamily, n, l, depth, gaussian);
    }
    // Adaptive sampling over 2x2 grids, from two grids (8 samples) up to 64 (256), one point per
    // noise threshold: its own curve, to set against the uniform grids (docs/trade.md).
    for (const float threshold : kAdaptiveThresholds) {
        add(kAdaptiveFamily, 2, 1, depth, gaussian,
            render::AdaptiveSampling{threshold, kAdaptiveMinSpp, kAdaptiveMaxSpp});
    }
    std::stable_sort(plan.begin(), plan.end(), [](const TradePoint& a, const TradePoint& b) {
        return EstimatedCost(a.settings) < EstimatedCost(b.settings);
    });
    return plan;
}

std::string CurveOf(const std::string& family) {
    static constexpr std::pair<const char*, const char*> kNames[] = {
        {kSppFamily, "spp"}, {kLightFamily, "light"}, {kDepthFamily, "depth"},
        {kBoxFamily, "box"}, {kGridFamily, "grid"},   {kAdaptiveFamily, "adaptive"}};
    for (const auto& [name, curve] : kNames) {
        if (family == name) return curve;
    }
    return family;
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
