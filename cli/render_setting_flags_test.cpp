// The three front doors of a render setting — the command line, an SDL image block and a
// RenderSettings arriving on the wire — admit exactly the values of the one table, each of them
// tried at and just past both of its limits.
#include "cli/render_setting_flags.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "common/farm/convert.h"
#include "common/scene/file_source.h"
#include "common/scene/sdl_parser.h"

namespace rayfarm::cli {
namespace {

// The command line's answer: empty if `--flag value` parses, else CLI11's message.
std::string CliError(const std::string& flag, const std::string& value) {
    CLI::App app;
    RenderSettingFlags flags;
    AddRenderSettingFlags(app, flags);
    std::vector<std::string> args{value, "--" + flag};  // CLI11 reads them from the back
    try {
        app.parse(args);
    } catch (const CLI::ParseError& e) {
        return e.what();
    }
    return "";
}

bool SdlAdmits(const char* key, const std::string& value) {
    scene::MemoryFileSource files({});
    return scene::ParseSdlText(std::string("image { ") + key + " " + value + " }\n", "s.sdl", files)
        .ok();
}

// The wire check's answer on a job whose settings are the defaults but for `field`.
Expected<render::RenderSettings> FromWire(const char* field, double value) {
    proto::RenderSettings wire;
    farm::ToProto(render::RenderSettings{}, &wire);
    const auto* descriptor = wire.GetDescriptor()->FindFieldByName(field);
    EXPECT_NE(descriptor, nullptr) << field;
    if (descriptor == nullptr) return Status::Error("no such field");
    const auto* reflection = wire.GetReflection();
    if (descriptor->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_FLOAT) {
        reflection->SetFloat(&wire, descriptor, float(value));
    } else {
        reflection->SetInt32(&wire, descriptor, int32_t(value));
    }
    return farm::FromProto(wire);
}

TEST(SettingLimits, EveryIntegerLimitHoldsOnTheCommandLineInSdlAndOnTheWire) {
    for (const settings::Setting<int>* s : settings::kIntegerSettings) {
        for (int value : {s->min - 1, s->min, s->max, s->max + 1}) {
            const bool admitted = s->Admits(value);
            const std::string text = std::to_string(value);
            const std::string cli = CliError(s->flag, text);
            EXPECT_EQ(cli.empty(), admitted) << "--" << s->flag << " " << text << ": " << cli;
            if (!admitted) {
                EXPECT_NE(cli.find("--" + std::string(s->flag)), std::string::npos) << cli;
                EXPECT_NE(cli.find("not in range " + std::to_string(s->min) + " to " +
                                   std::to_string(s->max)),
                          std::string::npos)
                    << cli;
            }
            if (s->sceneKey != nullptr) {
                EXPECT_EQ(SdlAdmits(s->sceneKey, text), admitted) << s->sceneKey << " " << text;
            }
            Expected<render::RenderSettings> wire = FromWire(s->wireField, value);
            EXPECT_EQ(wire.ok(), admitted) << s->wireField << " " << text;
            if (!wire.ok()) {
                EXPECT_NE(wire.status().message().find(s->wireField), std::string::npos);
            }
        }
    }
}

TEST(SettingLimits, EveryFloatLimitHoldsOnTheCommandLineAndOnTheWire) {
    for (const settings::Setting<float>* s : settings::kFloatSettings) {
        const float inf = std::numeric_limits<float>::infinity();
        for (float value : {std::nextafter(s->min, -inf), s->min, s->max,
                            std::nextafter(s->max, inf), std::nanf("")}) {
            const bool admitted = s->Admits(value);
            char text[32];
            std::snprintf(text, sizeof text, "%.9g", double(value));  // round-trips a float
            const std::string cli = CliError(s->flag, text);
            EXPECT_EQ(cli.empty(), admitted) << "--" << s->flag << " " << text << ": " << cli;
            EXPECT_EQ(FromWire(s->wireField, value).ok(), admitted) << s->wireField << " " << text;
        }
    }
}

TEST(SettingLimits, FlagsUnsetTakeTheScenesValueThenTheTablesDefault) {
    CLI::App app;
    RenderSettingFlags flags;
    AddRenderSettingFlags(app, flags);
    app.parse(std::vector<std::string>{"7", "--light-samples"});
    scene::ImageSettings scene;
    scene.lightSamples = 3;
    scene.maxDepth = 5;
    const render::RenderSettings merged = MergeSettings(flags, scene);
    EXPECT_EQ(merged.lightSamples, 7);
    EXPECT_EQ(merged.maxDepth, 5);
    EXPECT_EQ(merged.samplesPerAxis, settings::kSamplesPerAxis.byDefault);
    EXPECT_EQ(merged.width, settings::kWidth.byDefault);
    EXPECT_EQ(merged.filter, render::FilterKind::kGaussian);
}

TEST(SettingLimits, OnlyTheTablesFiltersAreNamed) {
    EXPECT_EQ(CliError("filter", "box"), "");
    EXPECT_NE(CliError("filter", "mitchell"), "");
}

// CLI11 alone would take "-1" as 2^64-1: a different image, silently.
TEST(SettingLimits, ANegativeSeedIsRefusedAndEveryUnsignedSeedAdmitted) {
    EXPECT_NE(CliError("seed", "-1").find("is not a seed"), std::string::npos);
    EXPECT_NE(CliError("seed", "1.5"), "");
    EXPECT_EQ(CliError("seed", "0"), "");
    EXPECT_EQ(CliError("seed", "18446744073709551615"), "");
    EXPECT_NE(CliError("seed", "18446744073709551616"), "");
}

TEST(CropFlag, TakesFourWholeNumbersAndRefusesAnythingElse) {
    EXPECT_EQ(CliError("crop", "0,0,16,9"), "");
    for (const char* bad : {"1,2,3", "1,2,3,4,5", "a,b,c,d", "1, 2,3,4", "-1,0,4,4", "1,2,3,4,"}) {
        EXPECT_NE(CliError("crop", bad).find("is not X0,Y0,X1,Y1"), std::string::npos) << bad;
    }
}

TEST(CropFlag, IsCheckedAgainstTheFrameTheSceneGives) {
    CLI::App app;
    RenderSettingFlags flags;
    AddRenderSettingFlags(app, flags);
    app.parse(std::vector<std::string>{"10,10,40,30", "--crop"});
    scene::ImageSettings scene;
    scene.width = 40;
    scene.height = 30;
    render::RenderSettings merged = MergeSettings(flags, scene);
    ASSERT_TRUE(merged.crop.has_value());
    EXPECT_EQ(*merged.crop, (render::CropWindow{10, 10, 40, 30}));
    EXPECT_TRUE(CheckMergedSettings(merged).ok());
    scene.width = 39;  // X1 is exclusive: 40 is one past a 39-pixel frame
    const Status outside = CheckMergedSettings(MergeSettings(flags, scene));
    EXPECT_NE(outside.message().find("--crop"), std::string::npos) << outside.message();
    EXPECT_NE(outside.message().find("reaches outside"), std::string::npos) << outside.message();
    EXPECT_TRUE(CheckMergedSettings(MergeSettings(RenderSettingFlags{}, scene)).ok());
}

TEST(CropFlag, ParseWholeNumbersReadsExactlyTheCountAsked) {
    EXPECT_EQ(ParseWholeNumbers("3,4", 2), (std::vector<int>{3, 4}));
    EXPECT_FALSE(ParseWholeNumbers("3,4", 1));
    EXPECT_FALSE(ParseWholeNumbers("3", 2));
    EXPECT_FALSE(ParseWholeNumbers("", 1));
    EXPECT_FALSE(ParseWholeNumbers("99999999999,1", 2));  // beyond an int
}

}  // namespace
}  // namespace rayfarm::cli
