#include "trade/study.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "trade/plot.h"

namespace rayfarm::trade {
namespace {

namespace fs = std::filesystem;

std::string ReadText(const fs::path& path) {
    std::ifstream in(path);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

std::vector<fs::path> ReferencesIn(const fs::path& folder) {
    std::vector<fs::path> references;
    for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
        if (entry.path().filename().string().find("_reference_") != std::string::npos) {
            references.push_back(entry.path());
        }
    }
    return references;
}

// A study small enough for a unit test: a 16x12 image, a 2x2 reference, and no budget, so that
// the first setting alone is measured.
class StudyTest : public testing::Test {
protected:
    void SetUp() override {
        out_ = fs::path(testing::TempDir()) /
               (std::string("trade_study_test_") +
                testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(out_);
        options_.scene = std::string(RAYFARM_SOURCE_DIR) + "/scenes/trade/gloss.sdl";
        options_.out = out_.string();
        options_.budget = 0;
        options_.width = 16;
        options_.height = 12;
        options_.threads = 1;
        options_.reference = {2, 2, 4};
        options_.quiet = true;
    }
    void TearDown() override { fs::remove_all(out_); }

    fs::path out_;
    StudyOptions options_;
};

TEST_F(StudyTest, WithoutGnuplotTheCsvAndScriptAreWrittenAndTheStudyFails) {
    const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
    ::setenv("PATH", "", 1);
    const StudyEnd end = RunStudy(options_);
    ::setenv("PATH", path.c_str(), 1);
    EXPECT_EQ(end, StudyEnd::kFailed);
    const std::string csv = ReadText(out_ / "gloss.csv");
    EXPECT_EQ(csv.substr(0, csv.find(',')), "family");
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 2);  // the header and the one setting
    EXPECT_TRUE(fs::exists(out_ / "gloss.gp"));
    EXPECT_FALSE(fs::exists(out_ / "gloss.png"));
}

TEST_F(StudyTest, AMissedTargetEndsTheStudyWithItsOwnExit) {
    fs::create_directories(out_);
    const fs::path empty = out_ / "empty.gp";
    std::ofstream(empty) << "";
    if (!RunGnuplot(empty.string()).ok()) GTEST_SKIP() << "gnuplot is not installed";
    options_.targetPsnr = 200;
    EXPECT_EQ(RunStudy(options_), StudyEnd::kTargetMissed);
    EXPECT_TRUE(fs::exists(out_ / "gloss.png"));
    const std::vector<fs::path> references = ReferencesIn(out_);
    ASSERT_EQ(references.size(), 1u);
    const fs::file_time_type rendered = fs::last_write_time(references[0]);

    options_.targetPsnr = 1;
    EXPECT_EQ(RunStudy(options_), StudyEnd::kDone);
    EXPECT_EQ(ReferencesIn(out_), references);  // read from the cache, not rendered again
    EXPECT_EQ(fs::last_write_time(references[0]), rendered);
}

TEST_F(StudyTest, ASceneThatDoesNotLoadIsBadInput) {
    options_.scene = (out_ / "missing.sdl").string();
    EXPECT_EQ(RunStudy(options_), StudyEnd::kBadInput);
}

}  // namespace
}  // namespace rayfarm::trade
