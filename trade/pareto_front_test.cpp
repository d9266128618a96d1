#include "trade/pareto_front.h"

#include <gtest/gtest.h>

namespace rayfarm::trade {
namespace {

TradePoint Point(int spp, int lightSamples, double seconds, double rmse, double psnr = 0) {
    TradePoint p;
    p.family = "spp";
    p.settings.samplesPerAxis = spp;
    p.settings.lightSamples = lightSamples;
    p.seconds = seconds;
    p.rmse = rmse;
    p.psnr = psnr;
    return p;
}

TEST(TradeFront, KeepsOnlyUndominatedPointsInOrderOfTime) {
    std::vector<TradePoint> points = {
        Point(4, 1, 0.4, 0.006),   // 0: front
        Point(1, 1, 0.05, 0.06),   // 1: front
        Point(3, 4, 0.5, 0.010),   // 2: slower than 0 and worse: dominated
        Point(2, 1, 0.1, 0.015),   // 3: front
        Point(8, 1, 2.0, 0.0036),  // 4: front
    };
    EXPECT_EQ(ParetoFront(points), (std::vector<size_t>{1, 3, 0, 4}));
}

TEST(TradeFront, NoiseLevelGainsDoNotJoin) {
    std::vector<TradePoint> points = {Point(2, 1, 0.1, 0.0100), Point(2, 2, 0.2, 0.0099)};
    EXPECT_EQ(ParetoFront(points).size(), 1u);  // 1% less error is the bar
    EXPECT_EQ(ParetoFront(points, 0.0).size(), 2u);
}

TEST(TradeFront, AnIdenticalImageFromAGreedierSettingNeverStandsForIt) {
    // More light samples under a point light: the same image, faster only by noise.
    std::vector<TradePoint> points = {Point(4, 1, 0.40, 0.006), Point(4, 8, 0.39, 0.006)};
    EXPECT_EQ(ParetoFront(points, 0.0), (std::vector<size_t>{0}));
}

TEST(TradeFront, CheapestReachingATarget) {
    std::vector<TradePoint> points = {Point(1, 1, 0.05, 0.06, 24.2), Point(2, 1, 0.1, 0.015, 36.4),
                                      Point(4, 1, 0.4, 0.006, 43.7),
                                      Point(8, 1, 2.0, 0.0036, 48.8)};
    EXPECT_EQ(CheapestReaching(points, 40.0), std::optional<size_t>(2));
    EXPECT_EQ(CheapestReaching(points, 60.0), std::nullopt);
}

}  // namespace
}  // namespace rayfarm::trade
