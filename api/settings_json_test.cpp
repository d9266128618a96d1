#include "api/settings_json.h"

#include <gtest/gtest.h>

#include "common/farm/convert.h"

namespace rayfarm::api {
namespace {

TEST(SettingsJson, RoundTripsEverySettingBitForBit) {
    render::RenderSettings s;
    s.width = 33;
    s.height = 17;
    s.samplesPerAxis = 3;
    s.seed = 18446744073709551615ull;
    s.maxDepth = 5;
    s.lightSamples = 7;
    s.filter = render::FilterKind::kBox;
    s.filterSigma = 0.3f;
    s.minContribution = 0.01f;
    s.tileSize = 9;
    s.crop = render::CropWindow{1, 2, 30, 15};
    const nlohmann::json json = nlohmann::json::parse(SettingsToJson(s).dump());
    Expected<render::RenderSettings> back = SettingsFromJson(json);
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_TRUE(farm::SameSettings(s, *back));
    EXPECT_EQ(json.at("tile"), 9);
    EXPECT_EQ(json.at("max-depth"), 5);
    EXPECT_EQ(json.at("crop"), (nlohmann::json{1, 2, 30, 15}));
    EXPECT_TRUE(SettingsToJson(render::RenderSettings{}).at("crop").is_null());
}

TEST(SettingsJson, AdaptiveSamplingRoundTripsAndIsAbsentWhenOff) {
    render::RenderSettings s;
    s.adaptive = render::AdaptiveSampling{0.0125f, 9, 100};
    const nlohmann::json json = nlohmann::json::parse(SettingsToJson(s).dump());
    EXPECT_EQ(json.at("adaptive").at("min-spp"), 9);
    Expected<render::RenderSettings> back = SettingsFromJson(json);
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_TRUE(farm::SameSettings(s, *back));
    EXPECT_FALSE(SettingsToJson(render::RenderSettings{}).contains("adaptive"));
    Expected<render::RenderSettings> defaults =
        SettingsFromJson(nlohmann::json{{"adaptive", nlohmann::json::object()}});
    ASSERT_TRUE(defaults.ok());
    EXPECT_EQ(defaults->adaptive, render::AdaptiveSampling{});
    Expected<render::RenderSettings> off = SettingsFromJson(nlohmann::json{{"adaptive", nullptr}});
    ASSERT_TRUE(off.ok());
    EXPECT_FALSE(off->adaptive.has_value());
}

TEST(SettingsJson, AbsentKeysTakeTheScenesValueThenTheDefault) {
    scene::ImageSettings scene;
    scene.width = 100;
    scene.samples = 2;
    Expected<render::RenderSettings> s = SettingsFromJson(nlohmann::json{{"width", 50}}, scene);
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(s->width, 50);                                // the request wins
    EXPECT_EQ(s->samplesPerAxis, 2);                        // then the scene
    EXPECT_EQ(s->height, render::RenderSettings{}.height);  // then the table
}

TEST(SettingsJson, RefusalsNameTheKey) {
    auto refused = [](const nlohmann::json& json) {
        Expected<render::RenderSettings> s = SettingsFromJson(json);
        return s.ok() ? std::string() : s.status().message();
    };
    EXPECT_NE(refused({{"spp", 0}}).find("\"spp\""), std::string::npos);
    EXPECT_NE(refused({{"spp", 65}}).find("1..64"), std::string::npos);
    EXPECT_NE(refused({{"width", 1.5}}).find("\"width\" must be an integer"), std::string::npos);
    EXPECT_NE(refused({{"width", 99999999999}}).find("\"width\""), std::string::npos);
    EXPECT_NE(refused({{"sigma", 9}}).find("\"sigma\""), std::string::npos);
    EXPECT_NE(refused({{"filter", "tent"}}).find("\"filter\""), std::string::npos);
    EXPECT_NE(refused({{"seed", -1}}).find("\"seed\""), std::string::npos);
    EXPECT_NE(refused({{"samples", 4}}).find("not a render setting"), std::string::npos);
    EXPECT_NE(refused(nlohmann::json::array()).find("object"), std::string::npos);
    EXPECT_NE(refused({{"tile", 8}, {"tile-size", 8}}).find("same setting"), std::string::npos);
    EXPECT_NE(refused({{"crop", {1, 2, 3}}}).find("\"crop\""), std::string::npos);
    EXPECT_NE(refused({{"crop", {0, 0, 700, 10}}}).find("crop"), std::string::npos);  // > width
    EXPECT_NE(refused({{"adaptive", true}}).find("\"adaptive\""), std::string::npos);
    EXPECT_NE(refused({{"adaptive", {{"max-spp", 0}}}}).find("\"max-spp\""), std::string::npos);
    EXPECT_NE(refused({{"adaptive", {{"noise-threshold", 2}}}}).find("\"noise-threshold\""),
              std::string::npos);
    EXPECT_NE(refused({{"adaptive", {{"spp", 2}}}}).find("not an adaptive"), std::string::npos);
}

TEST(SettingsJson, TakesTheSeedAsADecimalStringAndTileSizeAsTile) {
    Expected<render::RenderSettings> s =
        SettingsFromJson({{"seed", "18446744073709551615"}, {"tile-size", 12}});
    ASSERT_TRUE(s.ok()) << s.status().message();
    EXPECT_EQ(s->seed, 18446744073709551615ull);
    EXPECT_EQ(s->tileSize, 12);
    EXPECT_FALSE(SettingsFromJson({{"seed", "18446744073709551616"}}).ok());
    EXPECT_FALSE(SettingsFromJson({{"seed", "12x"}}).ok());
}

}  // namespace
}  // namespace rayfarm::api
