#include "common/farm/convert.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/settings/setting_table.h"

namespace rayfarm::farm {
namespace {

render::RenderSettings OddSettings() {
    render::RenderSettings s;
    s.width = 97;
    s.height = 31;
    s.samplesPerAxis = 3;
    s.seed = 0xfedcba9876543210ull;
    s.maxDepth = 5;
    s.lightSamples = 7;
    s.filter = render::FilterKind::kBox;
    s.filterSigma = 0.1f + 1e-7f;
    s.minContribution = 1.0f / 3.0f;
    s.tileSize = 13;
    return s;
}

TEST(ConvertTest, SettingsRoundTripExactly) {
    const render::RenderSettings s = OddSettings();
    proto::RenderSettings wire;
    ToProto(s, &wire);
    proto::RenderSettings parsed;
    ASSERT_TRUE(parsed.ParseFromString(wire.SerializeAsString()));
    Expected<render::RenderSettings> back = FromProto(parsed);
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_TRUE(SameSettings(s, *back));
    EXPECT_EQ(back->seed, s.seed);
    EXPECT_EQ(back->filter, render::FilterKind::kBox);
}

TEST(ConvertTest, SameSettingsSeesEveryField) {
    const render::RenderSettings s = OddSettings();
    render::RenderSettings t = s;
    t.minContribution = std::nextafter(s.minContribution, 1.0f);
    EXPECT_FALSE(SameSettings(s, t));
    t = s;
    t.tileSize += 1;
    EXPECT_FALSE(SameSettings(s, t));
    t = s;
    t.seed ^= 1;
    EXPECT_FALSE(SameSettings(s, t));
}

TEST(ConvertTest, ACropTravelsAndNoCropLeavesTheMessageAsItWas) {
    render::RenderSettings s = OddSettings();
    proto::RenderSettings whole;
    ToProto(s, &whole);
    EXPECT_FALSE(whole.has_crop());  // the journal header of a whole frame keeps its bytes
    s.crop = render::CropWindow{3, 4, 90, 5};
    proto::RenderSettings wire;
    ToProto(s, &wire);
    Expected<render::RenderSettings> back = FromProto(wire);
    ASSERT_TRUE(back.ok()) << back.status().message();
    ASSERT_TRUE(back->crop.has_value());
    EXPECT_EQ(*back->crop, *s.crop);
    EXPECT_TRUE(SameSettings(s, *back));
    render::RenderSettings t = s;
    t.crop->x1 += 1;
    EXPECT_FALSE(SameSettings(s, t));
    t.crop.reset();
    EXPECT_FALSE(SameSettings(s, t));
}

TEST(ConvertTest, AdaptiveSamplingTravelsAndOffLeavesTheMessageAsItWas) {
    render::RenderSettings s = OddSettings();
    proto::RenderSettings uniform;
    ToProto(s, &uniform);
    EXPECT_FALSE(uniform.has_adaptive());  // a uniform job's message keeps its bytes
    s.adaptive = render::AdaptiveSampling{0.0125f, 9, 100};
    proto::RenderSettings wire;
    ToProto(s, &wire);
    proto::RenderSettings parsed;
    ASSERT_TRUE(parsed.ParseFromString(wire.SerializeAsString()));
    Expected<render::RenderSettings> back = FromProto(parsed);
    ASSERT_TRUE(back.ok()) << back.status().message();
    ASSERT_TRUE(back->adaptive.has_value());
    EXPECT_EQ(*back->adaptive, *s.adaptive);
    EXPECT_TRUE(SameSettings(s, *back));
    render::RenderSettings t = s;
    t.adaptive->noiseThreshold = std::nextafter(s.adaptive->noiseThreshold, 1.0f);
    EXPECT_FALSE(SameSettings(s, t));
    t = s;
    t.adaptive->maxSpp += 1;
    EXPECT_FALSE(SameSettings(s, t));
    t.adaptive.reset();
    EXPECT_FALSE(SameSettings(s, t));
}

TEST(ConvertTest, AdaptiveSettingsOutOfTheTablesBoundsAreRefusedByName) {
    render::RenderSettings s = OddSettings();
    s.adaptive = render::AdaptiveSampling{};
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (const float threshold : {-0.001f, 1.5f, nan}) {
        proto::RenderSettings wire;
        ToProto(s, &wire);
        wire.mutable_adaptive()->set_noise_threshold(threshold);
        Expected<render::RenderSettings> bad = FromProto(wire);
        ASSERT_FALSE(bad.ok()) << threshold;
        EXPECT_NE(bad.status().message().find("noise_threshold"), std::string::npos);
    }
    for (const int spp : {0, -3, settings::kMaxSpp.max + 1}) {
        proto::RenderSettings wire;
        ToProto(s, &wire);
        wire.mutable_adaptive()->set_min_spp(spp);
        EXPECT_FALSE(FromProto(wire).ok()) << spp;
        ToProto(s, &wire);
        wire.mutable_adaptive()->set_max_spp(spp);
        Expected<render::RenderSettings> bad = FromProto(wire);
        ASSERT_FALSE(bad.ok()) << spp;
        EXPECT_NE(bad.status().message().find("max_spp"), std::string::npos);
    }
}

TEST(ConvertTest, ACropOutsideTheFrameOrEmptyIsRefused) {
    proto::RenderSettings wire;
    ToProto(OddSettings(), &wire);  // 97 x 31
    for (const render::CropWindow& bad :
         {render::CropWindow{0, 0, 98, 31}, render::CropWindow{0, 0, 97, 32},
          render::CropWindow{5, 5, 5, 6}, render::CropWindow{-1, 0, 4, 4},
          render::CropWindow{2, 9, 4, 3}}) {
        proto::CropWindow* crop = wire.mutable_crop();
        crop->set_x0(bad.x0);
        crop->set_y0(bad.y0);
        crop->set_x1(bad.x1);
        crop->set_y1(bad.y1);
        Expected<render::RenderSettings> refused = FromProto(wire);
        ASSERT_FALSE(refused.ok()) << bad.ToText();
        EXPECT_NE(refused.status().message().find("crop"), std::string::npos);
    }
}

TEST(ConvertTest, SettingsOutOfRangeNameTheField) {
    proto::RenderSettings wire;
    ToProto(OddSettings(), &wire);
    wire.set_samples_per_axis(0);
    Expected<render::RenderSettings> bad = FromProto(wire);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.status().message().find("samples_per_axis"), std::string::npos);

    ToProto(OddSettings(), &wire);
    wire.set_width(1 << 20);
    EXPECT_FALSE(FromProto(wire).ok());
    ToProto(OddSettings(), &wire);
    wire.set_filter(proto::FILTER_GAUSSIAN);
    wire.set_filter_sigma(std::numeric_limits<float>::quiet_NaN());
    EXPECT_FALSE(FromProto(wire).ok());
    ToProto(OddSettings(), &wire);
    wire.set_tile_size(-4);
    EXPECT_FALSE(FromProto(wire).ok());
}

TEST(ConvertTest, ColorsPackBitExactly) {
    std::vector<Color> colors = {Color(0.0f, -0.0f, 1.0f),
                                 Color(std::numeric_limits<float>::denorm_min(), 3.0e38f, -2.0f),
                                 Color(std::numeric_limits<float>::quiet_NaN(), 0.1f, 1e-30f)};
    std::string bytes = PackColors(colors);
    ASSERT_EQ(bytes.size(), 36u);
    // Little-endian on the wire: 1.0f is 0x3f800000, so its last byte comes last.
    EXPECT_EQ(static_cast<unsigned char>(bytes[8 + 3]), 0x3f);
    std::vector<Color> back;
    ASSERT_TRUE(UnpackColors(bytes, &back).ok());
    ASSERT_EQ(back.size(), colors.size());
    for (size_t i = 0; i < colors.size(); ++i) {
        for (int k = 0; k < 3; ++k) {
            EXPECT_EQ(std::bit_cast<uint32_t>(back[i][k]), std::bit_cast<uint32_t>(colors[i][k]));
        }
    }
    EXPECT_FALSE(UnpackColors(std::string(13, 'x'), &back).ok());
}

TEST(ConvertTest, TileResultRoundTrip) {
    render::TileResult r;
    r.tileIndex = 4;
    r.rect = render::TileRect{8, 16, 12, 20};
    r.interiorPixels = {Color(0.25f), Color(0.5f, 0.75f, 1.0f)};
    r.borderPartials.assign(9, Color(2.0f, 3.0f, 4.0f));
    r.rays.camera = 10;
    r.rays.shadow = 20;
    r.rays.reflection = 3;
    r.rays.refraction = 4;
    r.seconds = 0.125;
    proto::TileResult wire;
    ToProto(r, TileKey{77, 4, 2}, &wire);
    EXPECT_EQ(FromProto(wire.key()), (TileKey{77, 4, 2}));
    Expected<render::TileResult> back = FromProto(wire);
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back->tileIndex, 4);
    EXPECT_EQ(back->rect, r.rect);
    EXPECT_EQ(back->interiorPixels, r.interiorPixels);
    EXPECT_EQ(back->borderPartials, r.borderPartials);
    EXPECT_EQ(back->rays.total(), 37u);
    EXPECT_EQ(back->seconds, 0.125);

    wire.set_border_partials("abc");
    Expected<render::TileResult> bad = FromProto(wire);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.status().message().find("border partials"), std::string::npos);
}

TEST(ConvertTest, BundleRoundTripChecksHash) {
    SceneBundle bundle;
    bundle.mainFile = "scenes/a.sdl";
    bundle.format = scene::SceneFormat::kSdl;
    bundle.files = {{"scenes/a.sdl", "sphere {}"}, {"scenes/t.png", std::string("\0\1\2", 3)}};
    const std::string hash = BundleHash(bundle);
    proto::Bundle wire;
    ToProto(bundle, hash, &wire);
    Expected<SceneBundle> back = FromProto(wire);
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_EQ(back->files, bundle.files);
    EXPECT_EQ(back->mainFile, bundle.mainFile);

    wire.mutable_files(1)->set_content("tampered");
    Expected<SceneBundle> bad = FromProto(wire);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.status().message().find("hashes to"), std::string::npos);

    ToProto(bundle, hash, &wire);
    wire.set_main_file("elsewhere.sdl");
    EXPECT_FALSE(FromProto(wire).ok());
}

}  // namespace
}  // namespace rayfarm::farm
