#include "common/scene/load_scene.h"

#include <gtest/gtest.h>

#include <map>
#include <string>

namespace rayfarm::scene {
namespace {

using Files = std::map<std::string, std::string>;

std::string LoadError(const std::string& name, const std::string& text) {
    MemoryFileSource files(Files{{name, text}});
    Expected<Scene> scene = LoadScene(name, FormatFromPath(name), files);
    return scene.ok() ? "loaded" : scene.status().message();
}

TEST(LoadScene, AnEmptyOrCommentOnlySceneIsAnErrorThatSaysWhy) {
    const std::string nothing =
        ": error: the scene has no objects (no sphere, plane, triangle, mesh or cone) and no "
        "camera: nothing to render";
    EXPECT_EQ(LoadError("a.sdl", ""), "a.sdl" + nothing);
    EXPECT_EQ(LoadError("a.sdl", "# only a comment\n\n"), "a.sdl" + nothing);
    EXPECT_EQ(LoadError("a.nff", "# only a comment\n"), "a.nff" + nothing);
    EXPECT_EQ(LoadError("a.sdl", "camera { eye 0 0 9 }\nlight { center 0 5 0 }\n"),
              "a.sdl: error: the scene has no objects (no sphere, plane, triangle, mesh or "
              "cone): nothing to render");
}

TEST(LoadScene, AnyOneObjectIsEnough) {
    EXPECT_EQ(LoadError("a.sdl", "sphere { center 0 0 0 radius 1 }\n"), "loaded");
    EXPECT_EQ(LoadError("a.sdl", "plane { point 0 0 0 normal 0 1 0 }\n"), "loaded");
    EXPECT_EQ(LoadError("a.sdl", "triangle { vertices 0 0 0 1 0 0 0 1 0 }\n"), "loaded");
    EXPECT_EQ(LoadError("a.nff", "s 0 0 0 1\n"), "loaded");
}

}  // namespace
}  // namespace rayfarm::scene
