#include "worker/job_limits.h"

#include <gtest/gtest.h>

#include "common/render/tile_renderer.h"

namespace rayfarm::worker {
namespace {

render::RenderSettings Honest() {
    render::RenderSettings s;  // 640x480, 4x4 samples, depth 8, 32 px tiles
    return s;
}

JobLimits Generous() {
    JobLimits limits;
    limits.maxTileBytes = uint64_t(1) << 30;
    return limits;
}

// An owner who wants this worker kept to cheap jobs.
JobLimits Frugal() {
    JobLimits limits = Generous();
    limits.maxSamplesPerAxis = 8;
    limits.maxLightSamples = 16;
    limits.maxDepth = 12;
    return limits;
}

TEST(JobLimitsTest, AnHonestJobFits) {
    EXPECT_TRUE(CheckJob(Generous(), Honest()).ok());
    EXPECT_TRUE(CheckJob(Frugal(), Honest()).ok());
    // Everything the settings table admits, on small tiles.
    render::RenderSettings most = Honest();
    most.samplesPerAxis = settings::kSamplesPerAxis.max;
    most.lightSamples = settings::kLightSamples.max;
    most.maxDepth = settings::kMaxDepth.max;
    most.tileSize = 16;
    EXPECT_TRUE(CheckJob(Generous(), most).ok());
}

TEST(JobLimitsTest, EachCapNamesTheSettingTheLimitAndTheFlag) {
    struct Case {
        void (*change)(render::RenderSettings&);
        const char* words;
        const char* flag;
    };
    const Case cases[] = {
        {[](render::RenderSettings& s) { s.samplesPerAxis = 9; }, "samples per pixel 9x9",
         "--max-spp"},
        {[](render::RenderSettings& s) { s.lightSamples = 17; }, "light samples 17",
         "--max-light-samples"},
        {[](render::RenderSettings& s) { s.maxDepth = 13; }, "max depth 13", "--max-depth"},
        {[](render::RenderSettings& s) {
             s.tileSize = 4096;
             s.width = s.height = 4096;
         },
         "tile of 4096x4096 pixels", "--max-tile-memory"},
    };
    for (const Case& c : cases) {
        render::RenderSettings s = Honest();
        c.change(s);
        const Status status = CheckJob(Frugal(), s);
        ASSERT_FALSE(status.ok()) << c.words;
        EXPECT_NE(status.message().find(c.words), std::string::npos) << status.message();
        EXPECT_NE(status.message().find(c.flag), std::string::npos) << status.message();
    }
}

// The limit is on the whole peak, not only the renderer's grid: the result is also packed
// into its message and that message's frame.
TEST(JobLimitsTest, TheTileBytesCountTheMessageCopies) {
    const render::RenderSettings s = Honest();
    const render::TileMemory memory = render::TileMemoryOf(s);
    EXPECT_EQ(TileJobBytes(s), memory.renderBytes() + 2 * memory.resultBytes);
    JobLimits limits = Generous();
    limits.maxTileBytes = TileJobBytes(s);
    EXPECT_TRUE(CheckJob(limits, s).ok());
    limits.maxTileBytes -= 1;
    EXPECT_FALSE(CheckJob(limits, s).ok());
}

TEST(JobLimitsTest, TheDefaultIsAShareOfTheMachineSplitAmongThreads) {
    const uint64_t one = DefaultMaxTileBytes(1);
    EXPECT_GT(one, uint64_t(16) << 20);  // any machine that runs tests has 64 MiB
    EXPECT_EQ(DefaultMaxTileBytes(4), one / 4);
    EXPECT_EQ(DefaultMaxTileBytes(0), one);
    // An honest default render fits on every thread of a 64-core machine.
    EXPECT_LT(TileJobBytes(Honest()), one / 64);
}

TEST(JobLimitsTest, ByteSizesReadAsPeopleWriteThem) {
    EXPECT_EQ(ByteSize(640), "640 B");
    EXPECT_EQ(ByteSize(uint64_t(512) << 20), "512.0 MiB");
    EXPECT_EQ(ByteSize((uint64_t(3) << 30) + (uint64_t(200) << 20)), "3.2 GiB");
}

}  // namespace
}  // namespace rayfarm::worker
