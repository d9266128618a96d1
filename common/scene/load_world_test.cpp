#include "common/scene/load_world.h"

#include <gtest/gtest.h>

#include <map>
#include <string>

namespace rayfarm::scene {
namespace {

using Files = std::map<std::string, std::string>;

TEST(LoadWorld, BuildsTheWorldAndKeepsTheFilesImageSettings) {
    MemoryFileSource files(Files{{"scenes/a.sdl",
                                  "camera { eye 0 1 4  look_at 0 1 0 }\n"
                                  "image { width 32  height 24  samples 3 }\n"
                                  "sphere { center 0 1 0  radius 1 }\n"
                                  "light { center 0 5 0 }\n"}});
    Expected<LoadedWorld> loaded = LoadWorld("scenes/a.sdl", SceneFormat::kSdl, files);
    ASSERT_TRUE(loaded.ok()) << loaded.status().message();
    EXPECT_EQ(loaded->image.width, 32);
    EXPECT_EQ(loaded->image.height, 24);
    EXPECT_EQ(loaded->image.samples, 3);
    EXPECT_FALSE(loaded->image.maxDepth.has_value());
    EXPECT_EQ(loaded->world.lights.size(), 1u);
    EXPECT_EQ(loaded->world.renderFromWorldOffset, Vec3d(0, 1, 4));
    EXPECT_EQ(loaded->world.geometry.Stats().primitives, 1u);
}

TEST(LoadWorld, ParseErrorsCarryTheirLocation) {
    MemoryFileSource files(Files{{"scenes/a.sdl", "sphere { center 0 1 }\n"}});
    Expected<LoadedWorld> loaded = LoadWorld("scenes/a.sdl", SceneFormat::kSdl, files);
    ASSERT_FALSE(loaded.ok());
    EXPECT_EQ(loaded.status().message().rfind("scenes/a.sdl:1:", 0), 0u)
        << loaded.status().message();
}

// The parser only reads a texture; decoding it is the build's, and its error names both the
// scene and the texture.
TEST(LoadWorld, BuildErrorsNameTheSceneAndTheAsset) {
    MemoryFileSource files({{"scenes/a.sdl",
                             "material m { texture \"broken.png\" }\n"
                             "sphere { center 0 0 0  radius 1  material m }\n"},
                            {"scenes/broken.png", "definitely not a png"}});
    Expected<LoadedWorld> loaded = LoadWorld("scenes/a.sdl", SceneFormat::kSdl, files);
    ASSERT_FALSE(loaded.ok());
    const std::string& message = loaded.status().message();
    EXPECT_EQ(message.rfind("scenes/a.sdl: error: ", 0), 0u) << message;
    EXPECT_NE(message.find("scenes/broken.png"), std::string::npos) << message;
}

}  // namespace
}  // namespace rayfarm::scene
