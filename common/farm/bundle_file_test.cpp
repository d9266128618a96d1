#include "common/farm/bundle_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "common/scene/load_world.h"

namespace rayfarm::farm {
namespace {

namespace fs = std::filesystem;

const std::string kFarmData = std::string(RAYFARM_SOURCE_DIR) + "/tests/data/farm/";

std::string Slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void Spit(const std::string& path, const std::string& bytes) {
    fs::create_directories(fs::path(path).parent_path());
    std::ofstream(path, std::ios::binary) << bytes;
}

// A scene in a folder tree, as a user keeps one: main.sdl includes parts/features.sdl, whose
// texture is parts/checker.png (named relative to the file that names it).
class BundleFileTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ =
            (fs::temp_directory_path() / ("rayfarm-bundle-file-test-" + std::to_string(::getpid())))
                .string();
        fs::remove_all(dir_);
        Spit(dir_ + "/scene/main.sdl", "include \"parts/features.sdl\"\n");
        Spit(dir_ + "/scene/parts/features.sdl", Slurp(kFarmData + "features.sdl"));
        Spit(dir_ + "/scene/parts/checker.png", Slurp(kFarmData + "checker.png"));
    }
    void TearDown() override { fs::remove_all(dir_); }

    SceneBundle FromDisk() const {
        Expected<SceneBundle> bundle =
            BundleFromDisk(dir_ + "/scene/main.sdl", scene::SceneFormat::kSdl);
        EXPECT_TRUE(bundle.ok()) << bundle.status().message();
        return bundle.ok() ? *bundle : SceneBundle{};
    }

    std::string dir_;
};

TEST_F(BundleFileTest, NamesEveryFileRelativeToTheSceneFolder) {
    Expected<SceneBundle> portable = PortableBundle(FromDisk());
    ASSERT_TRUE(portable.ok()) << portable.status().message();
    EXPECT_EQ(portable->mainFile, "main.sdl");
    std::vector<std::string> names;
    for (const auto& [name, bytes] : portable->files) names.push_back(name);
    EXPECT_EQ(names,
              (std::vector<std::string>{"main.sdl", "parts/checker.png", "parts/features.sdl"}));
}

TEST_F(BundleFileTest, AFileReadBackRendersTheSameWorldAsTheFolder) {
    Expected<SceneBundle> portable = PortableBundle(FromDisk());
    ASSERT_TRUE(portable.ok()) << portable.status().message();
    const std::string path = dir_ + "/scene.rfb";
    ASSERT_TRUE(WriteBundleFile(*portable, path).ok());
    std::vector<std::string> beside;  // no temporary left beside it
    for (const auto& entry : fs::directory_iterator(dir_)) {
        beside.push_back(entry.path().filename().string());
    }
    std::sort(beside.begin(), beside.end());
    EXPECT_EQ(beside, (std::vector<std::string>{"scene", "scene.rfb"}));
    Expected<SceneBundle> read = ReadBundleFile(path);
    ASSERT_TRUE(read.ok()) << read.status().message();
    EXPECT_EQ(read->mainFile, portable->mainFile);
    EXPECT_EQ(read->files, portable->files);
    EXPECT_EQ(BundleHash(*read), BundleHash(*portable));

    // The folder moved away: the bundle still has everything.
    fs::remove_all(dir_ + "/scene");
    Expected<FarmScene> scene = FarmSceneOf(*read);
    ASSERT_TRUE(scene.ok()) << scene.status().message();
    EXPECT_EQ(scene->image.width, 96);
    EXPECT_EQ(scene->counts.lights, 2);
    scene::MemoryFileSource files(read->files);
    Expected<scene::LoadedWorld> world = scene::LoadWorld(read->mainFile, read->format, files);
    ASSERT_TRUE(world.ok()) << world.status().message();
    EXPECT_EQ(world->world.lights.size(), 2u);
}

TEST_F(BundleFileTest, AnAbsoluteReferenceIsRefusedNamingTheRule) {
    Spit(dir_ + "/scene/main.sdl", "include \"" + dir_ + "/scene/parts/features.sdl\"\n");
    Expected<SceneBundle> portable = PortableBundle(FromDisk());
    ASSERT_FALSE(portable.ok());
    EXPECT_NE(portable.status().message().find("absolute path"), std::string::npos)
        << portable.status().message();
}

TEST_F(BundleFileTest, ADamagedFileIsRefusedAndNamed) {
    Expected<SceneBundle> portable = PortableBundle(FromDisk());
    ASSERT_TRUE(portable.ok());
    const std::string path = dir_ + "/scene.rfb";
    ASSERT_TRUE(WriteBundleFile(*portable, path).ok());
    const std::string good = Slurp(path);

    auto refusal = [&](const std::string& bytes) {
        Spit(path, bytes);
        Expected<SceneBundle> read = ReadBundleFile(path);
        EXPECT_FALSE(read.ok());
        const std::string message = read.ok() ? "" : read.status().message();
        EXPECT_NE(message.find(path), std::string::npos) << message;
        return message;
    };
    EXPECT_NE(refusal(good.substr(0, good.size() / 2)).find("damaged"), std::string::npos);
    std::string flipped = good;
    flipped[flipped.size() - 10] = char(flipped[flipped.size() - 10] ^ 0x20);  // in the PNG
    EXPECT_NE(refusal(flipped).find("damaged"), std::string::npos);
    EXPECT_NE(refusal("camera { }\n").find("not a rayfarm scene bundle"), std::string::npos);
    EXPECT_NE(refusal("").find("not a rayfarm scene bundle"), std::string::npos);
    fs::remove(path);
    Expected<SceneBundle> missing = ReadBundleFile(path);
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.status().message().find("cannot read"), std::string::npos);
}

TEST_F(BundleFileTest, AFailedWriteLeavesNothing) {
    Expected<SceneBundle> portable = PortableBundle(FromDisk());
    ASSERT_TRUE(portable.ok());
    Status written = WriteBundleFile(*portable, dir_ + "/no/such/folder/scene.rfb");
    ASSERT_FALSE(written.ok());
    EXPECT_NE(written.message().find("no/such/folder/scene.rfb"), std::string::npos);
}

TEST(BundleFile, IsKnownByItsExtension) {
    EXPECT_TRUE(IsBundleFile("a/b.rfb"));
    EXPECT_TRUE(IsBundleFile("B.RFB"));
    EXPECT_FALSE(IsBundleFile("a.sdl"));
    EXPECT_FALSE(IsBundleFile("rfb"));
}

}  // namespace
}  // namespace rayfarm::farm
