#include "trade/report.h"

#include <gtest/gtest.h>

namespace rayfarm::trade {
namespace {

TradePoint Point(int spp, int lightSamples, double seconds, double rmse, double psnr) {
    TradePoint p;
    p.family = "spp";
    p.settings.samplesPerAxis = spp;
    p.settings.lightSamples = lightSamples;
    p.settings.maxDepth = 8;
    p.seconds = seconds;
    p.rays = 1000;
    p.rmse = rmse;
    p.psnr = psnr;
    p.ssim = 0.9;
    return p;
}

std::vector<std::string> Lines(const std::string& text) {
    std::vector<std::string> lines;
    size_t start = 0;
    for (size_t end; (end = text.find('\n', start)) != std::string::npos; start = end + 1) {
        lines.push_back(text.substr(start, end - start));
    }
    return lines;
}

TEST(TradeReport, CsvColumnsAndRowsAsDocumented) {
    std::vector<TradePoint> points = {Point(1, 1, 0.05, 0.06, 24.4), Point(3, 1, 0.5, 0.1, 20.0)};
    points[1].settings.filter = render::FilterKind::kBox;
    points[0].repetitions = 25;
    points[1].repetitions = 1;
    const std::vector<std::string> lines = Lines(TradeCsv(points));
    ASSERT_EQ(lines.size(), 3u);
    EXPECT_EQ(lines[0],
              "family,spp_per_axis,samples_per_pixel,light_samples,gloss_translucency_samples,"
              "max_depth,filter,seconds,rays,rays_per_second,rmse,psnr_db,ssim,pareto,renders,"
              "noise_threshold");
    EXPECT_EQ(lines[1], "spp,1,1,1,1,8,gaussian,0.050000,1000,20000,0.06,24.400,0.90000,1,25,");
    EXPECT_EQ(lines[2], "spp,3,9,1,9,8,box,0.500000,1000,2000,0.1,20.000,0.90000,0,1,");
}

TEST(TradeReport, TableListsOnlyTheFront) {
    std::vector<TradePoint> points = {Point(1, 1, 0.05, 0.06, 24.4), Point(3, 1, 0.5, 0.1, 20.0),
                                      Point(2, 1, 0.1, 0.015, 36.5)};
    const std::vector<std::string> lines = Lines(TradeTable(points));
    ASSERT_EQ(lines.size(), 3u);  // the header and two settings
    EXPECT_EQ(lines[1].find("  1x1 L1 d8 "), 0u);
    EXPECT_EQ(lines[2].find("  2x2 L1 d8 "), 0u);
}

TEST(TradeReport, SummaryNamesTheCheapestSettingAsFlags) {
    std::vector<TradePoint> points = {Point(1, 1, 0.05, 0.06, 24.4), Point(2, 4, 0.1, 0.015, 36.5)};
    const std::string summary = FrontSummary(points, 30.0);
    EXPECT_NE(summary.find("Pareto front of 2 settings measured"), std::string::npos);
    EXPECT_NE(summary.find("cheapest setting reaching 30.0 dB: 2x2 L4 d8 (0.100 s, 36.50 dB, "
                           "SSIM 0.9000): --spp 2 --light-samples 4 --max-depth 8 "
                           "--filter gaussian\n"),
              std::string::npos);
    EXPECT_NE(FrontSummary(points, 40.0).find("no setting measured reaches 40.0 dB\n"),
              std::string::npos);
    EXPECT_EQ(FrontSummary(points, std::nullopt).find("cheapest"), std::string::npos);
}

TradePoint AdaptivePoint(float threshold, double seconds, double psnr, uint64_t cameraRays) {
    TradePoint p = Point(2, 1, seconds, 0.01, psnr);
    p.family = "adaptive (2x2 grids)";
    p.settings.width = 10;
    p.settings.height = 10;
    p.settings.adaptive = render::AdaptiveSampling{threshold, 8, 256};
    p.cameraRays = cameraRays;
    return p;
}

TEST(TradeReport, AnAdaptivePointReportsTheSamplesItChoseAndItsThreshold) {
    const std::vector<std::string> lines = Lines(TradeCsv({AdaptivePoint(0.004f, 0.2, 40, 1234)}));
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[1],
              "adaptive (2x2 grids),2,12.34,1,12.34,8,gaussian,0.200000,1000,5000,0.01,40.000,"
              "0.90000,1,0,0.004");
    EXPECT_NE(FrontSummary({AdaptivePoint(0.004f, 0.2, 40, 1234)}, 30.0)
                  .find("2x2 L1 d8 adaptive 0.004 (0.200 s, 40.00 dB, SSIM 0.9000): --spp 2 "
                        "--light-samples 1 --max-depth 8 --filter gaussian --adaptive "
                        "--noise-threshold 0.004 --min-spp 8 --max-spp 256\n"),
              std::string::npos);
}

TEST(TradeReport, AdaptiveIsSetAgainstTheUniformFourByFourAtItsPsnr) {
    const std::vector<TradePoint> points = {
        Point(4, 1, 0.6, 0.006, 43.7), AdaptivePoint(0.008f, 0.1, 41.0, 900),
        AdaptivePoint(0.004f, 0.3, 44.0, 2000), AdaptivePoint(0.002f, 0.5, 46.0, 4000)};
    EXPECT_EQ(AdaptiveAgainstUniform(points),
              "adaptive sampling: 2x2 L1 d8 adaptive 0.004 reaches uniform 4x4 L1 d8's 43.70 dB "
              "(44.00 dB, 20.0 samples per pixel) in 0.300 s against 0.600 s: 2.00x less time\n");
    std::vector<TradePoint> slower = {points[0], points[2]};
    slower[1].seconds = 0.9;
    EXPECT_NE(AdaptiveAgainstUniform(slower).find("0.900 s against 0.600 s: 1.50x more time\n"),
              std::string::npos);
    EXPECT_NE(AdaptiveAgainstUniform({points[0], points[1]}).find("no threshold measured reaches"),
              std::string::npos);
    EXPECT_EQ(AdaptiveAgainstUniform({points[0]}), "");
    EXPECT_EQ(AdaptiveAgainstUniform({points[1]}), "");
}

}  // namespace
}  // namespace rayfarm::trade
