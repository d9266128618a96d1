// The rayfarm command as a user meets it: flags, errors, outputs, exit codes.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "common/image/compare.h"
#include "common/image/image.h"
#include "common/render/traversal_simd.h"

namespace {

namespace fs = std::filesystem;

struct CommandResult {
    int exitCode = -1;
    std::string out, err;
};

class Cli : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("rayfarm_cli_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    // Runs `rayfarm ARGS` with a time bound, capturing both streams; `environment` is put in
    // front of the command (VAR=value ...).
    CommandResult Rayfarm(const std::string& args, const std::string& environment = "") {
        const std::string out = (dir_ / "stdout").string(), err = (dir_ / "stderr").string();
        const std::string command = environment + " timeout 120 " +
                                    std::string(RAYFARM_BIN_DIR) + "/rayfarm " +
                                    args + " >" + out + " 2>" + err + " </dev/null";
        int status = std::system(command.c_str());
        CommandResult run;
        run.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        run.out = Slurp(out);
        run.err = Slurp(err);
        return run;
    }
    static std::string Slurp(const std::string& path) {
        std::ifstream in(path);
        std::ostringstream s;
        s << in.rdbuf();
        return s.str();
    }
    std::string Write(const std::string& name, const std::string& text) {
        std::ofstream(dir_ / name) << text;
        return (dir_ / name).string();
    }
    std::string Path(const std::string& name) const { return (dir_ / name).string(); }
    static std::string Source(const std::string& relative) {
        return std::string(RAYFARM_SOURCE_DIR) + "/" + relative;
    }

    fs::path dir_;
};

constexpr const char* kSmallScene = R"(camera { eye 0 1 4  look_at 0 0.5 0  up 0 1 0  fov 40 }
image { width 32  height 24  samples 2 }
material red { kd 0.8 0.2 0.2  ks 0.3  phong 40 }
plane { point 0 0 0  normal 0 1 0 }
sphere { center 0 0.6 0  radius 0.6  material red }
light { center 2 4 3  radius 0.5  color 1 1 1  intensity 1 }
)";

TEST_F(Cli, RendersAndReportsRaysAsJson) {
    const std::string scene = Write("small.sdl", kSmallScene);
    CommandResult run = Rayfarm("render " + scene + " -o " + Path("a.png") + " --stats " + Path("s.json"));
    ASSERT_EQ(run.exitCode, 0) << run.err;
    EXPECT_NE(run.out.find("Mrays/s"), std::string::npos);
    nlohmann::json stats = nlohmann::json::parse(Slurp(Path("s.json")));
    EXPECT_EQ(stats["width"], 32);
    EXPECT_EQ(stats["samples_per_pixel"], 4);
    EXPECT_EQ(stats["rays"]["camera"], 32 * 24 * 4);
    const uint64_t sum = stats["rays"]["camera"].get<uint64_t>() +
                         stats["rays"]["shadow"].get<uint64_t>() +
                         stats["rays"]["reflection"].get<uint64_t>() +
                         stats["rays"]["refraction"].get<uint64_t>();
    EXPECT_EQ(stats["rays"]["total"].get<uint64_t>(), sum);
    // The scene has no mirrors or glass: it traces no such rays.
    EXPECT_EQ(stats["rays"]["reflection"], 0);
    EXPECT_EQ(stats["rays"]["refraction"], 0);
    EXPECT_EQ(stats["geometry"]["see_through_primitives"], 0);
    auto metadata = rayfarm::image::ReadMetadata(Path("a.png"));
    ASSERT_TRUE(metadata.ok()) << metadata.status().message();
    EXPECT_EQ(metadata->at("rayfarm:scene"), scene);
    EXPECT_NE(metadata->at("rayfarm:settings").find("32x24 spp=2x2"), std::string::npos);
}

// A farm render's coordinator parses the scene once and builds no BVH: its summary counts the
// scene instead, and its image is the single-process image.
TEST_F(Cli, FarmRenderCountsTheSceneAndMatchesThisProcess) {
    const std::string scene = Write("small.sdl", kSmallScene);
    CommandResult farm = Rayfarm("render " + scene + " -o " + Path("farm.exr") +
                                 " --workers 1 --stats " + Path("farm.json"));
    ASSERT_EQ(farm.exitCode, 0) << farm.err;
    EXPECT_NE(farm.out.find("scene of 1 primitives read once; the workers build the BVH"),
              std::string::npos)
        << farm.out;
    const nlohmann::json stats = nlohmann::json::parse(Slurp(Path("farm.json")));
    EXPECT_FALSE(stats.contains("geometry"));
    EXPECT_EQ(stats["scene_counts"]["spheres"], 1);
    EXPECT_EQ(stats["scene_counts"]["planes"], 1);
    EXPECT_EQ(stats["scene_counts"]["lights"], 1);
    EXPECT_TRUE(stats.contains("farm"));
    ASSERT_EQ(Rayfarm("render " + scene + " -o " + Path("here.exr") + " -q").exitCode, 0);
    CommandResult same = Rayfarm("compare " + Path("farm.exr") + " " + Path("here.exr"));
    EXPECT_EQ(same.exitCode, 0) << same.out;
    EXPECT_NE(same.out.find("identical"), std::string::npos);
}

TEST_F(Cli, FlagsOverrideTheScene) {
    const std::string scene = Write("small.sdl", kSmallScene);
    ASSERT_EQ(Rayfarm("render " + scene + " -o " + Path("a.exr") + " --width 20 --height 10 -q")
                  .exitCode, 0);
    auto image = rayfarm::image::ReadImage(Path("a.exr"));
    ASSERT_TRUE(image.ok());
    EXPECT_EQ(image->width, 20);
    EXPECT_EQ(image->height, 10);
}

TEST_F(Cli, SameBytesForOneAndTwoThreadsAndAnyTile) {
    const std::string scene = Write("small.sdl", kSmallScene);
    ASSERT_EQ(Rayfarm("render " + scene + " -o " + Path("a.exr") + " --threads 1 --tile 7 -q").exitCode, 0);
    ASSERT_EQ(Rayfarm("render " + scene + " -o " + Path("b.exr") + " --threads 2 --tile 32 -q").exitCode, 0);
    CommandResult same = Rayfarm("compare " + Path("a.exr") + " " + Path("b.exr"));
    EXPECT_EQ(same.exitCode, 0) << same.out;
    EXPECT_NE(same.out.find("identical"), std::string::npos);
}

// A farm may mix machines with and without AVX: the BVH node test must give the same bytes
// either way. The showcase has a mesh, spheres, planes, mirrors, glass and soft shadows.
TEST_F(Cli, SameBytesWithSseAndAvxNodeTests) {
    const std::string scene = Source("scenes/showcase.sdl");
    const std::string size = " --width 64 --height 48 --spp 2 -q --stats ";
    ASSERT_EQ(Rayfarm("render " + scene + " -o " + Path("sse.exr") + size + Path("sse.json"),
                      "RAYFARM_SIMD=sse")
                  .exitCode, 0);
    ASSERT_EQ(Rayfarm("render " + scene + " -o " + Path("auto.exr") + size + Path("auto.json"))
                  .exitCode, 0);
    EXPECT_EQ(nlohmann::json::parse(Slurp(Path("sse.json")))["geometry"]["traversal_simd"], "sse");
    const nlohmann::json stats = nlohmann::json::parse(Slurp(Path("auto.json")));
    const std::string simd = stats["geometry"]["traversal_simd"];
    EXPECT_EQ(simd, rayfarm::render::CpuHasAvx() ? "avx" : "sse");
    CommandResult same = Rayfarm("compare " + Path("sse.exr") + " " + Path("auto.exr"));
    EXPECT_EQ(same.exitCode, 0) << same.out;
    EXPECT_NE(same.out.find("identical"), std::string::npos);
}

TEST_F(Cli, CompareExitCodes) {
    const std::string scene = Write("small.sdl", kSmallScene);
    ASSERT_EQ(Rayfarm("render " + scene + " -o " + Path("a.exr") + " -q").exitCode, 0);
    ASSERT_EQ(Rayfarm("render " + scene + " -o " + Path("b.exr") + " --seed 5 -q").exitCode, 0);
    CommandResult differ = Rayfarm("compare " + Path("a.exr") + " " + Path("b.exr"));
    EXPECT_EQ(differ.exitCode, 1);
    EXPECT_NE(differ.out.find("psnr"), std::string::npos);
    EXPECT_EQ(Rayfarm("compare " + Path("a.exr") + " " + Path("b.exr") + " --tolerance 10").exitCode, 0);
    CommandResult missing = Rayfarm("compare " + Path("a.exr") + " " + Path("nothing.exr"));
    EXPECT_EQ(missing.exitCode, 2);
    EXPECT_NE(missing.err.find("nothing.exr"), std::string::npos);
}

TEST_F(Cli, SceneErrorsNameFileLineAndColumnAndRenderNothing) {
    const std::string scene = Write("typo.sdl", "camera { eye 0 1 4  look_at 0 0 0 }\n"
                                                "sphere { center 0 0 0  raduis 1 }\n");
    CommandResult run = Rayfarm("render " + scene + " -o " + Path("a.png"));
    EXPECT_NE(run.exitCode, 0);
    EXPECT_NE(run.err.find("typo.sdl:2:24"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("radius"), std::string::npos) << run.err;
    EXPECT_FALSE(fs::exists(Path("a.png")));
}

TEST_F(Cli, BadFlagsAreErrors) {
    const std::string scene = Write("small.sdl", kSmallScene);
    EXPECT_NE(Rayfarm("render " + scene + " -o " + Path("a.png") + " --bogus").exitCode, 0);
    EXPECT_NE(Rayfarm("render " + scene + " -o " + Path("a.png") + " --spp 0").exitCode, 0);
    EXPECT_NE(Rayfarm("render " + scene + " -o " + Path("a.png") + " --threads x").exitCode, 0);
    CommandResult ext = Rayfarm("render " + scene + " -o " + Path("a.xyz"));
    EXPECT_NE(ext.exitCode, 0);
    EXPECT_NE(ext.err.find("unknown image format"), std::string::npos);
    CommandResult folder = Rayfarm("render " + scene + " -o " + Path("no/such/a.png"));
    EXPECT_NE(folder.exitCode, 0);
    EXPECT_NE(folder.err.find("does not exist"), std::string::npos);
    EXPECT_NE(Rayfarm("render " + Path("missing.sdl") + " -o " + Path("a.png")).exitCode, 0);
    CommandResult help = Rayfarm("render --help");
    EXPECT_EQ(help.exitCode, 0);
    for (const char* flag : {"--spp", "--width", "--height", "--threads", "--seed", "--tile",
                             "--max-depth", "--stats", "--light-samples", "--filter",
                             "--transfer", "--workers", "--listen", "--preview"}) {
        EXPECT_NE(help.out.find(flag), std::string::npos) << flag;
    }
}

TEST_F(Cli, NffRendersAndConvertsToEquivalentSdl) {
    const std::string nff = Source("tests/data/spd/balls-s1.nff");
    ASSERT_EQ(Rayfarm("render " + nff + " -o " + Path("nff.exr") + " --width 48 --height 48 --spp 1 -q")
                  .exitCode, 0);
    ASSERT_EQ(Rayfarm("convert " + nff + " -o " + Path("balls.sdl")).exitCode, 0);
    ASSERT_EQ(Rayfarm("render " + Path("balls.sdl") + " -o " + Path("sdl.exr") +
                      " --width 48 --height 48 --spp 1 -q").exitCode, 0);
    auto c = rayfarm::image::CompareFiles(Path("nff.exr"), Path("sdl.exr"));
    ASSERT_TRUE(c.ok());
    EXPECT_GT(c->psnr, 60.0);
}

// The converted file finds its textures from wherever it is written, and a missing output
// folder is named.
TEST_F(Cli, ConvertWritesAssetPathsRelativeToTheOutput) {
    fs::create_directories(dir_ / "scenes" / "textures");
    fs::create_directories(dir_ / "out" / "u");
    fs::copy_file(Source("scenes/textures/checker.png"), dir_ / "scenes" / "textures" / "c.png");
    Write("scenes/t.sdl",
          "material m { kd 1 texture \"textures/c.png\" }\n"
          "sphere { center 0 0 0 radius 1 material m }\nlight { center 0 5 5 }\n");
    const std::string inDir = "cd " + dir_.string() + " &&";
    ASSERT_EQ(Rayfarm("convert scenes/t.sdl -o out/u/rt.sdl", inDir).exitCode, 0);
    EXPECT_NE(Slurp(Path("out/u/rt.sdl")).find("\"../../scenes/textures/c.png\""),
              std::string::npos)
        << Slurp(Path("out/u/rt.sdl"));
    EXPECT_EQ(Rayfarm("render out/u/rt.sdl -o out/u/rt.png --width 8 --height 8 -q", inDir)
                  .exitCode,
              0);
    const CommandResult missing = Rayfarm("convert scenes/t.sdl -o out/nodir/x.sdl", inDir);
    EXPECT_EQ(missing.exitCode, 1);
    EXPECT_NE(missing.err.find("out/nodir/x.sdl: cannot write: the folder out/nodir does not "
                               "exist"),
              std::string::npos)
        << missing.err;
}

}  // namespace
