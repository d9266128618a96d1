#include "trade/plot.h"

#include <gtest/gtest.h>

namespace rayfarm::trade {
namespace {

TradePoint Point(const std::string& family, int spp, double seconds, double rmse) {
    TradePoint p;
    p.family = family;
    p.settings.samplesPerAxis = spp;
    p.settings.lightSamples = 1;
    p.settings.maxDepth = 8;
    p.seconds = seconds;
    p.rmse = rmse;
    p.psnr = 30;
    return p;
}

TEST(TradePlot, OneDataBlockPerFamilyThenTheFront) {
    const std::vector<TradePoint> points = {Point("spp", 1, 0.05, 0.06), Point("box", 2, 0.5, 0.1),
                                            Point("spp", 2, 0.1, 0.015)};
    EXPECT_EQ(GnuplotData(points, {"spp", "box"}),
              "# spp\n0.05 0.06 \"1x1 L1 d8\"\n0.1 0.015 \"2x2 L1 d8\"\n\n\n"
              "# box\n0.5 0.1 \"2x2 L1 d8\"\n\n\n"
              "# pareto front: time, rmse, label\n"
              "0.05 0.06 \"1x1 L1 d8 (30.0 dB)\"\n0.1 0.015 \"2x2 L1 d8 (30.0 dB)\"\n");
}

TEST(TradePlot, ScriptQuotesPathsAndIndexesTheFrontAfterTheFamilies) {
    const std::vector<TradePoint> points = {Point("spp", 1, 0.05, 0.06)};
    const std::string script = GnuplotScript("it's.dat", "out.png", "title", {"spp"}, points);
    EXPECT_NE(script.find("set output 'out.png'\n"), std::string::npos);
    EXPECT_NE(script.find("'it''s.dat' index 0 using 1:2 with points"), std::string::npos);
    EXPECT_NE(script.find("'it''s.dat' index 1 using 1:2 with lines"), std::string::npos);
    EXPECT_NE(script.find("set xrange [0.0333333:0.3]\n"), std::string::npos);
}

TEST(TradePlot, NoRangesWithoutAPositiveTime) {
    const std::string script = GnuplotScript("d", "p", "t", {}, {Point("spp", 1, 0.0, 0.06)});
    EXPECT_EQ(script.find("xrange"), std::string::npos);
}

}  // namespace
}  // namespace rayfarm::trade
