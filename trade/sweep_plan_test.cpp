#include "trade/sweep_plan.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <iterator>
#include <map>
#include <set>

namespace rayfarm::trade {
namespace {

render::RenderSettings Base() {
    render::RenderSettings base;
    base.width = 32;
    base.height = 24;
    base.seed = 7;
    return base;
}

// The plan's own cost model, restated: the order the budget relies on.
double Cost(const render::RenderSettings& s) {
    const double uniform =
        s.samplesPerAxis * s.samplesPerAxis * (1.0 + s.lightSamples) * (1.0 + 0.1 * s.maxDepth);
    if (!s.adaptive) return uniform;
    return uniform * (2.0 + 0.02 / std::max(s.adaptive->noiseThreshold, 1e-4f));
}

TEST(SweepPlan, CheapestFirstAndEachSettingOnce) {
    const std::vector<TradePoint> plan = PlanSweep(Base(), 8, 16);
    std::set<std::string> seen;
    for (size_t i = 0; i < plan.size(); ++i) {
        EXPECT_TRUE(seen.insert(plan[i].settings.Describe()).second) << plan[i].settings.Describe();
        if (i > 0) {
            EXPECT_LE(Cost(plan[i - 1].settings), Cost(plan[i].settings));
        }
        EXPECT_EQ(plan[i].settings.width, 32);
        EXPECT_EQ(plan[i].settings.seed, 7u);
    }
    EXPECT_EQ(plan.front().settings.samplesPerAxis, 1);
    EXPECT_EQ(plan.back().settings.samplesPerAxis, 8);
    EXPECT_EQ(plan.back().settings.lightSamples, 8);
    EXPECT_FALSE(plan.back().settings.adaptive.has_value());
}

TEST(SweepPlan, OneKnobAtATimePlusTheGrid) {
    std::map<std::string, int> perFamily;
    for (const TradePoint& p : PlanSweep(Base(), 8, 16)) ++perFamily[p.family];
    // A setting two sweeps share counts in the first that plans it.
    EXPECT_EQ(perFamily["spp (= gloss/translucency samples)"], 8);  // 1x1 .. 8x8
    EXPECT_EQ(perFamily["light samples"], 7);         // 2x2 L1 was planned by the spp sweep
    EXPECT_EQ(perFamily["depth limit"], 8);           // 4x4 L2 d1 .. d8
    EXPECT_EQ(perFamily["box filter"], 4);            // 1x1, 2x2, 4x4, 8x8
    EXPECT_EQ(perFamily["spp x light samples"], 8);   // 16 cells, 8 already planned
    EXPECT_EQ(perFamily["adaptive (2x2 grids)"], 5);  // one per threshold
}

TEST(SweepPlan, TheAdaptiveCurveIsTwoByTwoGridsAtEachThreshold) {
    std::vector<float> thresholds;
    for (const TradePoint& p : PlanSweep(Base(), 8, 16)) {
        if (!p.settings.adaptive) continue;
        EXPECT_EQ(p.family, "adaptive (2x2 grids)");
        EXPECT_EQ(p.settings.samplesPerAxis, 2);
        EXPECT_EQ(p.settings.lightSamples, 1);
        EXPECT_EQ(p.settings.adaptive->minSpp, kAdaptiveMinSpp);
        EXPECT_EQ(p.settings.adaptive->maxSpp, kAdaptiveMaxSpp);
        thresholds.push_back(p.settings.adaptive->noiseThreshold);
    }
    // Cheapest first: the loosest threshold.
    EXPECT_EQ(thresholds,
              std::vector<float>(std::begin(kAdaptiveThresholds), std::end(kAdaptiveThresholds)));
}

TEST(SweepPlan, LimitsBoundTheKnobsTheySweep) {
    for (const TradePoint& p : PlanSweep(Base(), 2, 3)) {
        EXPECT_LE(p.settings.maxDepth, 3) << p.settings.Describe();
        // The depth sweep stays at 4x4 whatever the camera samples' limit: it sweeps depth.
        EXPECT_LE(p.settings.samplesPerAxis, p.family == "depth limit" ? 4 : 2)
            << p.settings.Describe();
    }
}

TEST(SweepPlan, EveryFamilyHasItsCurveName) {
    std::set<std::string> curves;
    for (const TradePoint& p : PlanSweep(Base(), 8, 16)) curves.insert(CurveOf(p.family));
    EXPECT_EQ(curves, std::set<std::string>(std::begin(kCurves), std::end(kCurves)));
    EXPECT_EQ(CurveOf("something new"), "something new");
}

TEST(SweepPlan, FamiliesInTheOrderTheyFirstAppear) {
    std::vector<TradePoint> points(4);
    points[0].family = "b";
    points[1].family = "a";
    points[2].family = "b";
    points[3].family = "c";
    EXPECT_EQ(FamiliesInOrder(points), (std::vector<std::string>{"b", "a", "c"}));
}

}  // namespace
}  // namespace rayfarm::trade
