#include "common/scene/file_source.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace rayfarm::scene {
namespace {

namespace fs = std::filesystem;

class RecordingFileSourceTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() / ("rayfarm_file_source_" + std::to_string(::getpid()));
        fs::create_directories(dir_);
    }
    void TearDown() override {
        std::error_code ignored;
        fs::remove_all(dir_, ignored);
    }
    std::string Write(const std::string& name, const std::string& text) {
        const std::string path = (dir_ / name).string();
        std::ofstream(path, std::ios::binary) << text;
        return path;
    }

    fs::path dir_;
};

// A second read is answered from the recording: the bytes the first read saw, even if the file
// changed on disk meanwhile, so the bundle and the parse agree.
TEST_F(RecordingFileSourceTest, ReadsEachFileFromDiskOnce) {
    RecordingFileSource files;
    const std::string path = Write("a.sdl", "first");
    Expected<std::string> first = files.Read(path);
    ASSERT_TRUE(first.ok()) << first.status().message();
    EXPECT_EQ(*first, "first");
    Write("a.sdl", "changed");
    Expected<std::string> second = files.Read(path);
    ASSERT_TRUE(second.ok());
    EXPECT_EQ(*second, "first");
    ASSERT_EQ(files.filesRead().size(), 1u);
    EXPECT_EQ(files.filesRead()[0], path);
    EXPECT_EQ(files.recorded().at(path), "first");
}

TEST_F(RecordingFileSourceTest, RecordsEveryFileAndNoFailedOne) {
    RecordingFileSource files;
    const std::string a = Write("a.sdl", "A");
    const std::string b = Write("b.obj", "B");
    ASSERT_TRUE(files.Read(b).ok());
    ASSERT_TRUE(files.Read(a).ok());
    Expected<std::string> missing = files.Read((dir_ / "gone.png").string());
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.status().message().find("gone.png"), std::string::npos);
    // filesRead keeps the order of first reads; the recording is by name.
    EXPECT_EQ(files.filesRead(), (std::vector<std::string>{b, a}));
    const std::map<std::string, std::string> taken = files.TakeRecorded();
    EXPECT_EQ(taken, (std::map<std::string, std::string>{{a, "A"}, {b, "B"}}));
}

}  // namespace
}  // namespace rayfarm::scene
