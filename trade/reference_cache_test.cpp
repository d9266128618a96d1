#include "trade/reference_cache.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

namespace rayfarm::trade {
namespace {

namespace fs = std::filesystem;

class ReferenceCacheTest : public testing::Test {
protected:
    void SetUp() override {
        folder_ = fs::path(testing::TempDir()) /
                  (std::string("reference_cache_test_") +
                   testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(folder_);
        fs::create_directories(folder_);
        scene_ = (folder_ / "room.sdl").string();
        mesh_ = (folder_ / "mesh.obj").string();
        Write(scene_, "scene bytes");
        Write(mesh_, "mesh bytes");
    }
    void TearDown() override { fs::remove_all(folder_); }

    static void Write(const std::string& path, const std::string& bytes) {
        std::ofstream(path, std::ios::binary) << bytes;
    }
    std::string PathFor(const render::RenderSettings& reference) {
        Expected<std::string> path = ReferenceCachePath("out", scene_, {scene_, mesh_}, reference);
        EXPECT_TRUE(path.ok()) << path.status().message();
        return path ? *path : "";
    }

    fs::path folder_;
    std::string scene_, mesh_;
};

TEST_F(ReferenceCacheTest, NamedAfterTheSceneAndAHash) {
    const std::string path = PathFor(render::RenderSettings());
    EXPECT_TRUE(std::regex_match(path, std::regex("out/room_reference_[0-9a-f]{16}\\.exr")))
        << path;
    EXPECT_EQ(PathFor(render::RenderSettings()), path);  // the same inputs find the same image
}

TEST_F(ReferenceCacheTest, AnAssetOrASettingChangedNeverFindsTheOldImage) {
    const std::string before = PathFor(render::RenderSettings());
    render::RenderSettings deeper;
    deeper.maxDepth += 1;
    EXPECT_NE(PathFor(deeper), before);
    Write(mesh_, "mesh bytes, edited");
    EXPECT_NE(PathFor(render::RenderSettings()), before);
}

TEST_F(ReferenceCacheTest, AFileGoneIsAnError) {
    fs::remove(mesh_);
    Expected<std::string> path =
        ReferenceCachePath("out", scene_, {scene_, mesh_}, render::RenderSettings());
    ASSERT_FALSE(path.ok());
    EXPECT_NE(path.status().message().find("mesh.obj: cannot read"), std::string::npos);
}

TEST(ReferenceSettings, TheReferenceQualityWithASeedOfItsOwn) {
    render::RenderSettings base;
    base.width = 80;
    base.seed = 5;
    const render::RenderSettings reference = ReferenceSettings(base, {12, 6, 9});
    EXPECT_EQ(reference.width, 80);
    EXPECT_EQ(reference.samplesPerAxis, 12);
    EXPECT_EQ(reference.lightSamples, 6);
    EXPECT_EQ(reference.maxDepth, 9);
    EXPECT_NE(reference.seed, base.seed);
}

}  // namespace
}  // namespace rayfarm::trade
