// An SDL file that includes an NFF scene and adds the renderer's own settings around it.
#include <gtest/gtest.h>

#include "common/scene/sdl_parser.h"

namespace rayfarm::scene {
namespace {

constexpr const char* kNff = R"(v
from 0 0 5
at 0 0 0
up 0 1 0
angle 40
hither 1
resolution 64 48
b 0.1 0.2 0.3
l 3 3 3
f 1 0 0 0.7 0.3 20 0 1
s 0 0 0 1
f 0 1 0 0.7 0 1 0.5 1.5
s 2 0 0 0.5
)";

Expected<Scene> Parse(const std::string& sdl) {
    MemoryFileSource files({{"scenes/spd.nff", kNff}, {"scenes/top.sdl", sdl}});
    return ParseSdlFile("scenes/top.sdl", files);
}

TEST(SdlIncludeNff, MergesTheNffSceneAndKeepsItsMaterialNames) {
    Expected<Scene> scene = Parse(
        "include \"spd.nff\"\n"
        "image { samples 3 }\n"
        "sphere { center 0 -2 0  radius 0.5  material f1 }\n");
    ASSERT_TRUE(scene.ok()) << scene.status().message();
    EXPECT_EQ(scene->image.width, 64);
    EXPECT_EQ(scene->image.samples, 3);
    EXPECT_EQ(scene->image.maxDepth, 5);  // SPD's rule, from the NFF parser
    EXPECT_EQ(scene->background, Vec3d(0.1, 0.2, 0.3));
    ASSERT_EQ(scene->spheres.size(), 3u);
    // Material indices of the NFF shapes point at the NFF materials after SDL's built-in one.
    EXPECT_EQ(scene->materials[scene->spheres[0].material].name, "f0");
    EXPECT_EQ(scene->materials[scene->spheres[1].material].name, "f1");
    EXPECT_EQ(scene->spheres[2].material, scene->spheres[1].material);
}

TEST(SdlIncludeNff, OverrideAddsSoftShadowsGlossAndTranslucency) {
    Expected<Scene> scene = Parse(
        "include \"spd.nff\"\n"
        "override { light_radius 0.5  gloss 0.05  translucency 0.1 }\n");
    ASSERT_TRUE(scene.ok()) << scene.status().message();
    ASSERT_EQ(scene->lights.size(), 1u);
    EXPECT_EQ(scene->lights[0].radius, 0.5);
    const Material& mirror = scene->materials[scene->spheres[0].material];  // Ks 0.3
    const Material& glass = scene->materials[scene->spheres[1].material];   // Ks 0, T 0.5
    EXPECT_EQ(mirror.gloss, 0.05);
    EXPECT_EQ(mirror.translucency, 0.0);
    EXPECT_EQ(glass.gloss, 0.0);
    EXPECT_EQ(glass.translucency, 0.1);
}

TEST(SdlIncludeNff, TheNffCameraCountsAsGivenAtTheInclude) {
    Expected<Scene> scene = Parse("include \"spd.nff\"\ncamera { eye 0 0 1  look_at 0 0 0 }\n");
    ASSERT_FALSE(scene.ok());
    EXPECT_NE(scene.status().message().find("scenes/top.sdl:2:1: error: 'camera' given twice"),
              std::string::npos)
        << scene.status().message();
}

TEST(SdlIncludeNff, NffErrorsKeepTheirLocation) {
    MemoryFileSource files(
        {{"scenes/bad.nff", "s 0 0 0 -1\n"}, {"scenes/top.sdl", "include \"bad.nff\"\n"}});
    Expected<Scene> scene = ParseSdlFile("scenes/top.sdl", files);
    ASSERT_FALSE(scene.ok());
    EXPECT_NE(scene.status().message().find("scenes/bad.nff:1:"), std::string::npos)
        << scene.status().message();
}

TEST(SdlIncludeNff, OverrideRejectsNegativeValues) {
    Expected<Scene> scene = Parse("include \"spd.nff\"\noverride { light_radius -1 }\n");
    ASSERT_FALSE(scene.ok());
    EXPECT_NE(scene.status().message().find("top.sdl:2:"), std::string::npos);
}

}  // namespace
}  // namespace rayfarm::scene
