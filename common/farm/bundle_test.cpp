#include "common/farm/bundle.h"

#include <gtest/gtest.h>

namespace rayfarm::farm {
namespace {

TEST(BundleTest, HashDependsOnEveryPart) {
    SceneBundle b;
    b.mainFile = "a.sdl";
    b.files = {{"a.sdl", "x"}, {"t.png", "yz"}};
    const std::string h = BundleHash(b);
    EXPECT_EQ(h.size(), 16u);
    EXPECT_EQ(BundleHash(b), h);

    SceneBundle moved = b;  // same bytes, split differently between the files
    moved.files = {{"a.sdl", "xy"}, {"t.png", "z"}};
    EXPECT_NE(BundleHash(moved), h);
    SceneBundle renamed = b;
    renamed.files = {{"a.sdl", "x"}, {"u.png", "yz"}};
    EXPECT_NE(BundleHash(renamed), h);
    SceneBundle nff = b;
    nff.format = scene::SceneFormat::kNff;
    EXPECT_NE(BundleHash(nff), h);
}

TEST(BundleTest, FromDiskNamesAMissingScene) {
    Expected<SceneBundle> bundle = BundleFromDisk("no/such/scene.sdl", scene::SceneFormat::kSdl);
    ASSERT_FALSE(bundle.ok());
    EXPECT_NE(bundle.status().message().find("no/such/scene.sdl"), std::string::npos)
        << bundle.status().message();
}

}  // namespace
}  // namespace rayfarm::farm
