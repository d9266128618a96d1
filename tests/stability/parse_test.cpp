// Every bad number in a scene file (NaN, infinity, a value that overflows) is rejected when the
// file is parsed, with file:line:column pointing at it, so that no non-finite value can reach
// the renderer from a scene. The renderer works in single precision: a value that is finite as
// a double but overflows a float (a radius of 1e39) is as bad as infinity.
#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <string>

#include "common/scene/build_world.h"
#include "common/scene/nff_parser.h"
#include "common/scene/sdl_parser.h"

namespace rayfarm::stability {
namespace {

struct BadNumber {
    const char* name;
    const char* text;      // the scene
    const char* location;  // "line:column" the error must name
};

void PrintTo(const BadNumber& b, std::ostream* out) { *out << b.name; }

std::string BadNumberName(const ::testing::TestParamInfo<BadNumber>& info) {
    return info.param.name;
}

class SdlBadNumberTest : public ::testing::TestWithParam<BadNumber> {};

TEST_P(SdlBadNumberTest, IsRejectedAtParseTimeWithItsLocation) {
    scene::MemoryFileSource files({});
    Expected<scene::Scene> parsed = scene::ParseSdlText(GetParam().text, "bad.sdl", files);
    ASSERT_FALSE(parsed.ok()) << GetParam().text;
    const std::string& message = parsed.status().message();
    EXPECT_EQ(message.rfind(std::string("bad.sdl:") + GetParam().location + ":", 0), 0u) << message;
}

INSTANTIATE_TEST_SUITE_P(
    Values, SdlBadNumberTest,
    ::testing::Values(
        BadNumber{"nan", "sphere { center 0 0 nan radius 1 }\n", "1:21"},
        BadNumber{"NaN_case", "sphere {\n  center 0 0 0\n  radius NaN\n}\n", "3:10"},
        BadNumber{"inf", "light { center 0 inf 0 }\n", "1:18"},
        BadNumber{"minus_inf", "background 0 -inf 0\n", "1:14"},
        BadNumber{"infinity", "ambient infinity 0 0\n", "1:9"},
        BadNumber{"overflow_double", "sphere { center 1e999 0 0 radius 1 }\n", "1:17"},
        BadNumber{"overflow_negative", "camera { eye 0 0 -1e400 }\n", "1:18"},
        BadNumber{"hex_float", "sphere { center 0x1p3 0 0 }\n", "1:17"},
        BadNumber{"overflow_float_radius", "sphere { center 0 0 0 radius 1e39 }\n", "1:30"},
        BadNumber{"overflow_float_position", "sphere { center 0 -4e38 0 radius 1 }\n", "1:19"},
        BadNumber{"overflow_float_intensity", "light { center 0 1 0 intensity 1e300 }\n", "1:32"},
        BadNumber{"overflow_float_vertex", "triangle { vertices 0 0 0  1 0 0  0 1e39 0 }\n",
                  "1:37"}),
    BadNumberName);

TEST(NffBadNumberTest, IsRejectedAtParseTimeWithItsLocation) {
    for (const char* text : {"b 0.1 nan 0.3\n", "b 0.1 inf 0.3\n", "b 0.1 1e999 0.3\n"}) {
        Expected<scene::Scene> parsed = scene::ParseNffText(text, "bad.nff");
        ASSERT_FALSE(parsed.ok()) << text;
        EXPECT_EQ(parsed.status().message().rfind("bad.nff:1:7:", 0), 0u)
            << parsed.status().message();
    }
}

// What does parse must build into a world whose every value is finite.
TEST(ParseTest, LargestAcceptedValuesBuildAFiniteWorld) {
    scene::MemoryFileSource files({});
    Expected<scene::Scene> parsed = scene::ParseSdlText(
        "camera { eye 0 0 1e30  look_at 0 0 0 }\n"
        "sphere { center 0 0 0  radius 1e30 }\n"
        "light { center 1e30 1e30 1e30  intensity 1e30 }\n",
        "big.sdl", files);
    ASSERT_TRUE(parsed.ok()) << parsed.status().message();
    Expected<render::World> world = scene::BuildWorld(*parsed, files);
    ASSERT_TRUE(world.ok()) << world.status().message();
    for (const render::LightData& l : world->lights) {
        EXPECT_TRUE(std::isfinite(l.center.x) && std::isfinite(l.intensity.x));
    }
}

// Two values the parser accepts can still be 6e38 apart, beyond the float range, once the eye
// is the origin: the world is refused rather than built with an infinity in it.
TEST(ParseTest, OverflowRelativeToTheCameraIsRefused) {
    scene::MemoryFileSource files({});
    Expected<scene::Scene> parsed = scene::ParseSdlText(
        "camera { eye 0 0 -3e38  look_at 0 0 0 }\nsphere { center 0 0 3e38  radius 1 }\n",
        "far.sdl", files);
    ASSERT_TRUE(parsed.ok()) << parsed.status().message();
    Expected<render::World> world = scene::BuildWorld(*parsed, files);
    ASSERT_FALSE(world.ok());
    EXPECT_EQ(world.status().message(),
              "sphere 1: its position relative to the camera overflows single precision");
}

}  // namespace
}  // namespace rayfarm::stability
