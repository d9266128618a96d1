// The rayfarm command as a user meets it: flags, errors, outputs, exit codes.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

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
        const std::string command = environment + " timeout 120 " + std::string(RAYFARM_BIN_DIR) +
                                    "/rayfarm " + args + " >" + out + " 2>" + err + " </dev/null";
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
    CommandResult run =
        Rayfarm("render " + scene + " -o " + Path("a.png") + " --stats " + Path("s.json"));
    ASSERT_EQ(run.exitCode, 0) << run.err;
    EXPECT_NE(run.out.find("Mrays/s"), std::string::npos);
    nlohmann::json stats = nlohmann::json::parse(Slurp(Path("s.json")));
    EXPECT_EQ(stats["width"], 32);
    EXPECT_EQ(stats["samples_per_pixel"], 4);
    EXPECT_EQ(stats["rays"]["camera"], 32 * 24 * 4);
    const uint64_t sum =
        stats["rays"]["camera"].get<uint64_t>() + stats["rays"]["shadow"].get<uint64_t>() +
        stats["rays"]["reflection"].get<uint64_t>() + stats["rays"]["refraction"].get<uint64_t>();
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

// --verify on the farm: the summary and the stats say what was checked; the image is the same.
TEST_F(Cli, FarmRenderWithVerifySaysWhatItChecked) {
    const std::string scene = Write("small.sdl", kSmallScene);
    CommandResult farm = Rayfarm("render " + scene + " -o " + Path("farm.exr") +
                                 " --tile 8 --workers 2 --verify 0.5 --stats " + Path("farm.json"));
    ASSERT_EQ(farm.exitCode, 0) << farm.err;
    // 4x3 tiles of 8 px, half of them checked.
    EXPECT_NE(farm.out.find("verify: 6 tiles checked, 0 mismatches, 0 tiles re-rendered"),
              std::string::npos)
        << farm.out;
    const nlohmann::json stats = nlohmann::json::parse(Slurp(Path("farm.json")));
    EXPECT_EQ(stats["farm"]["verify"]["tiles_checked"], 6);
    EXPECT_EQ(stats["farm"]["verify"]["blocked"].size(), 0u);
    ASSERT_EQ(Rayfarm("render " + scene + " -o " + Path("here.exr") + " -q").exitCode, 0);
    EXPECT_EQ(Rayfarm("compare " + Path("farm.exr") + " " + Path("here.exr")).exitCode, 0);
    // Out of range, or without a farm to verify: errors.
    EXPECT_NE(
        Rayfarm("render " + scene + " -o " + Path("a.exr") + " --workers 1 --verify 1.5").exitCode,
        0);
    CommandResult here = Rayfarm("render " + scene + " -o " + Path("a.exr") + " --verify 0.5");
    EXPECT_EQ(here.exitCode, 2);
    EXPECT_NE(here.err.find("--verify"), std::string::npos) << here.err;
}

TEST_F(Cli, FlagsOverrideTheScene) {
    const std::string scene = Write("small.sdl", kSmallScene);
    ASSERT_EQ(
        Rayfarm("render " + scene + " -o " + Path("a.exr") + " --width 20 --height 10 -q").exitCode,
        0);
    auto image = rayfarm::image::ReadImage(Path("a.exr"));
    ASSERT_TRUE(image.ok());
    EXPECT_EQ(image->width, 20);
    EXPECT_EQ(image->height, 10);
}

TEST_F(Cli, SameBytesForOneAndTwoThreadsAndAnyTile) {
    const std::string scene = Write("small.sdl", kSmallScene);
    ASSERT_EQ(
        Rayfarm("render " + scene + " -o " + Path("a.exr") + " --threads 1 --tile 7 -q").exitCode,
        0);
    ASSERT_EQ(
        Rayfarm("render " + scene + " -o " + Path("b.exr") + " --threads 2 --tile 32 -q").exitCode,
        0);
    CommandResult same = Rayfarm("compare " + Path("a.exr") + " " + Path("b.exr"));
    EXPECT_EQ(same.exitCode, 0) << same.out;
    EXPECT_NE(same.out.find("identical"), std::string::npos);
}

// --crop: the window of the whole image, on the farm too, with the crop in the metadata; a
// window outside the frame the scene gives (32x24) or an empty one is refused before the work.
TEST_F(Cli, ACropIsTheWindowOfTheWholeImageAndABadOneIsRefused) {
    const std::string scene = Write("small.sdl", kSmallScene);
    ASSERT_EQ(Rayfarm("render " + scene + " -o " + Path("whole.exr") + " -q").exitCode, 0);
    CommandResult here =
        Rayfarm("render " + scene + " -o " + Path("here.exr") + " -q --crop 5,3,17,11 --tile 4");
    ASSERT_EQ(here.exitCode, 0) << here.err;
    CommandResult farm =
        Rayfarm("render " + scene + " -o " + Path("farm.exr") + " -q --crop 5,3,17,11 --workers 2");
    ASSERT_EQ(farm.exitCode, 0) << farm.err;
    auto whole = rayfarm::image::ReadImage(Path("whole.exr"));
    ASSERT_TRUE(whole.ok()) << whole.status().message();
    for (const char* name : {"here.exr", "farm.exr"}) {
        auto part = rayfarm::image::ReadImage(Path(name));
        ASSERT_TRUE(part.ok()) << part.status().message();
        ASSERT_EQ(part->width, 12);
        ASSERT_EQ(part->height, 8);
        for (int y = 0; y < 8; ++y) {
            for (int x = 0; x < 12; ++x) {
                ASSERT_EQ(part->at(x, y), whole->at(x + 5, y + 3)) << name << " " << x << "," << y;
            }
        }
    }
    auto metadata = rayfarm::image::ReadMetadata(Path("here.exr"));
    ASSERT_TRUE(metadata.ok()) << metadata.status().message();
    EXPECT_NE(metadata->at("rayfarm:settings").find("crop=5,3,17,11"), std::string::npos);

    for (const char* bad : {"0,0,33,24", "0,0,32,25", "4,4,4,8"}) {
        CommandResult refused =
            Rayfarm("render " + scene + " -o " + Path("bad.png") + " --crop " + bad);
        EXPECT_EQ(refused.exitCode, 2) << bad;
        EXPECT_NE(refused.err.find("--crop"), std::string::npos) << refused.err;
        EXPECT_NE(refused.err.find("32x24"), std::string::npos) << refused.err;
        EXPECT_FALSE(fs::exists(Path("bad.png")));
    }
    CommandResult syntax = Rayfarm("render " + scene + " -o " + Path("bad.png") + " --crop 1,2,3");
    EXPECT_EQ(syntax.exitCode, 2);
    EXPECT_NE(syntax.err.find("X0,Y0,X1,Y1"), std::string::npos) << syntax.err;
}

// rayfarm trace: the sample's ray tree, as text and as JSON, whose pixel value is the rendered
// image's; a pixel outside the frame or a sample outside the pixel is refused.
TEST_F(Cli, TracePrintsASamplesRayTreeWhosePixelIsTheImages) {
    const std::string scene = Write("small.sdl", kSmallScene);
    CommandResult text = Rayfarm("trace " + scene + " --pixel 16,8 --sample 3");
    ASSERT_EQ(text.exitCode, 0) << text.err;
    for (const char* part : {"pixel 16,8, sample 3 of 4", "#0 camera, depth 1", "hits sphere 0",
                             "light sample", "sample colour", "pixel value"}) {
        EXPECT_NE(text.out.find(part), std::string::npos) << part << "\n" << text.out;
    }
    CommandResult json = Rayfarm("trace " + scene + " --pixel 16,8 --sample 3 --format json");
    ASSERT_EQ(json.exitCode, 0) << json.err;
    const nlohmann::json trace = nlohmann::json::parse(json.out);
    EXPECT_EQ(trace["rays"][0]["kind"], "camera");
    EXPECT_EQ(trace["rays"][0]["hit"]["shape"], "sphere");
    ASSERT_EQ(Rayfarm("render " + scene + " -o " + Path("a.exr") + " -q").exitCode, 0);
    auto image = rayfarm::image::ReadImage(Path("a.exr"));
    ASSERT_TRUE(image.ok()) << image.status().message();
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(trace["pixel_value"][c].get<float>(), image->at(16, 8)[c]) << c;
    }
    CommandResult outside = Rayfarm("trace " + scene + " --pixel 32,0");
    EXPECT_EQ(outside.exitCode, 2);
    EXPECT_NE(outside.err.find("outside the 32x24 frame"), std::string::npos) << outside.err;
    CommandResult sample = Rayfarm("trace " + scene + " --pixel 0,0 --sample 4");
    EXPECT_EQ(sample.exitCode, 2);
    EXPECT_NE(sample.err.find("0 to 3"), std::string::npos) << sample.err;
    EXPECT_EQ(Rayfarm("trace " + scene + " --pixel 1,2,3").exitCode, 2);
}

// A farm may mix machines with and without AVX: the BVH node test must give the same bytes
// either way. The showcase has a mesh, spheres, planes, mirrors, glass and soft shadows.
TEST_F(Cli, SameBytesWithSseAndAvxNodeTests) {
    const std::string scene = Source("scenes/showcase.sdl");
    const std::string size = " --width 64 --height 48 --spp 2 -q --stats ";
    ASSERT_EQ(Rayfarm("render " + scene + " -o " + Path("sse.exr") + size + Path("sse.json"),
                      "RAYFARM_SIMD=sse")
                  .exitCode,
              0);
    ASSERT_EQ(
        Rayfarm("render " + scene + " -o " + Path("auto.exr") + size + Path("auto.json")).exitCode,
        0);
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
    EXPECT_EQ(
        Rayfarm("compare " + Path("a.exr") + " " + Path("b.exr") + " --tolerance 10").exitCode, 0);
    CommandResult missing = Rayfarm("compare " + Path("a.exr") + " " + Path("nothing.exr"));
    EXPECT_EQ(missing.exitCode, 3);  // an input that cannot be read
    EXPECT_NE(missing.err.find("nothing.exr"), std::string::npos);
}

TEST_F(Cli, SceneErrorsNameFileLineAndColumnAndRenderNothing) {
    const std::string scene = Write("typo.sdl",
                                    "camera { eye 0 1 4  look_at 0 0 0 }\n"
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
    EXPECT_EQ(folder.exitCode, 2);
    EXPECT_NE(folder.err.find("does not exist"), std::string::npos);
    EXPECT_NE(Rayfarm("render " + Path("missing.sdl") + " -o " + Path("a.png")).exitCode, 0);
    CommandResult help = Rayfarm("render --help");
    EXPECT_EQ(help.exitCode, 0);
    for (const char* flag :
         {"--spp", "--width", "--height", "--threads", "--seed", "--tile", "--max-depth", "--stats",
          "--light-samples", "--filter", "--transfer", "--workers", "--listen", "--preview"}) {
        EXPECT_NE(help.out.find(flag), std::string::npos) << flag;
    }
}

// CLI11 alone says "The following arguments were not expected" and "A subcommand is required".
TEST_F(Cli, AMisspelledFlagOrVerbIsNamedWithTheNearestOne) {
    const std::string scene = Write("small.sdl", kSmallScene);
    CommandResult flag = Rayfarm("render " + scene + " -o " + Path("a.png") + " --wdith 100");
    EXPECT_EQ(flag.exitCode, 2);
    EXPECT_NE(flag.err.find("unknown option '--wdith'; did you mean '--width'?"), std::string::npos)
        << flag.err;
    CommandResult joined = Rayfarm("render " + scene + " -o " + Path("a.png") + " --thread=2");
    EXPECT_NE(joined.err.find("unknown option '--thread'; did you mean '--threads'?"),
              std::string::npos)
        << joined.err;
    CommandResult verb = Rayfarm("rendr " + scene + " -o " + Path("a.png"));
    EXPECT_EQ(verb.exitCode, 2);
    EXPECT_NE(verb.err.find("unknown command 'rendr'; did you mean 'render'?"), std::string::npos)
        << verb.err;
    CommandResult far = Rayfarm("render " + scene + " -o " + Path("a.png") + " --zzzzzzzz");
    EXPECT_EQ(far.exitCode, 2);
    EXPECT_NE(far.err.find("unknown option '--zzzzzzzz'"), std::string::npos) << far.err;
    EXPECT_EQ(far.err.find("did you mean"), std::string::npos) << far.err;
    EXPECT_FALSE(fs::exists(Path("a.png")));
}

// Each of these used to be taken and mean something else: seed 2^64-1, port 34463, a preview
// never written, ZeroMQ's bare "Invalid argument".
TEST_F(Cli, ValuesThatWouldMeanSomethingElseAreRefusedBeforeAnythingStarts) {
    const std::string scene = Write("small.sdl", kSmallScene);
    const std::string render = "render " + scene + " -o " + Path("a.png");
    CommandResult seed = Rayfarm(render + " --seed -1");
    EXPECT_EQ(seed.exitCode, 2);
    EXPECT_NE(seed.err.find("is not a seed"), std::string::npos) << seed.err;
    CommandResult port = Rayfarm(render + " --workers 1 --listen tcp://127.0.0.1:99999");
    EXPECT_EQ(port.exitCode, 2);
    EXPECT_NE(port.err.find("port '99999'"), std::string::npos) << port.err;
    EXPECT_NE(port.err.find("1 to 65535"), std::string::npos) << port.err;
    CommandResult scheme = Rayfarm(render + " --listen 127.0.0.1:23471");
    EXPECT_EQ(scheme.exitCode, 2);
    EXPECT_NE(scheme.err.find("tcp://HOST:PORT or ipc://PATH"), std::string::npos) << scheme.err;
    CommandResult preview = Rayfarm(render + " --preview " + Path("p.png"));
    EXPECT_EQ(preview.exitCode, 2);
    EXPECT_NE(preview.err.find("--preview is for farm renders"), std::string::npos) << preview.err;
    EXPECT_FALSE(fs::exists(Path("a.png")));
    EXPECT_FALSE(fs::exists(Path("p.png")));
}

// A folder nobody may create files in (root included) and an .exr without the image module:
// both used to be found only after the render, named by the hidden temporary file.
TEST_F(Cli, AnOutputThatCannotBeWrittenIsRefusedBeforeTheRender) {
    const std::string scene = Write("small.sdl", kSmallScene);
    CommandResult denied = Rayfarm("render " + scene + " -o /proc/rayfarm-cli-test.png");
    EXPECT_EQ(denied.exitCode, 2);
    EXPECT_NE(denied.err.find("cannot write image /proc/rayfarm-cli-test.png: cannot create a "
                              "file in /proc"),
              std::string::npos)
        << denied.err;
    EXPECT_EQ(denied.err.find(".tmp-"), std::string::npos) << denied.err;
    EXPECT_EQ(denied.out, "");  // no summary: nothing was rendered
    CommandResult encoder = Rayfarm("render " + scene + " -o " + Path("a.exr"),
                                    "RAYFARM_IMAGE_MODULE=" + Path("no-such-module.so"));
    EXPECT_EQ(encoder.exitCode, 2);
    EXPECT_NE(encoder.err.find("cannot write image " + Path("a.exr")), std::string::npos)
        << encoder.err;
    EXPECT_EQ(encoder.out, "");
    EXPECT_FALSE(fs::exists(Path("a.exr")));
    // PNG needs no module: the same environment renders it.
    EXPECT_EQ(Rayfarm("render " + scene + " -o " + Path("a.png") + " -q",
                      "RAYFARM_IMAGE_MODULE=" + Path("no-such-module.so"))
                  .exitCode,
              0);
    EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 4)
        << "the probe file was left behind";  // small.sdl, a.png, stdout, stderr
}

TEST_F(Cli, ARenderTooLargeForTheMemoryIsRefusedWithTheEstimate) {
    const std::string scene = Write("small.sdl", kSmallScene);
    const std::string args =
        " --width 4096 --height 4096 --threads 2 --test-memory-available-mb 100";
    for (const std::string farm : {"", " --workers 1"}) {
        CommandResult big = Rayfarm("render " + scene + " -o " + Path("a.png") + args + farm);
        EXPECT_EQ(big.exitCode, 2) << farm;
        // 4096 x 4096 pixels x 28 bytes: the frame alone is 448 MB.
        EXPECT_NE(big.err.find("needs about"), std::string::npos) << big.err;
        EXPECT_NE(big.err.find("the frame 448 MB"), std::string::npos) << big.err;
        EXPECT_NE(big.err.find("100 MB is available; lower --width and --height"),
                  std::string::npos)
            << big.err;
        EXPECT_FALSE(fs::exists(Path("a.png")));
    }
    EXPECT_EQ(
        Rayfarm("render " + scene + " -o " + Path("a.png") + " -q --test-memory-available-mb 100")
            .exitCode,
        0);
}

TEST_F(Cli, AnUnlitSceneRendersWithAWarning) {
    const std::string scene = Write("dark.sdl",
                                    "camera { eye 0 1 4  look_at 0 0 0 }\n"
                                    "image { width 8  height 6 }\n"
                                    "sphere { center 0 0 0  radius 1 }\n");
    for (const std::string farm : {"", " --workers 1"}) {
        CommandResult run = Rayfarm("render " + scene + " -o " + Path("a.png") + " -q" + farm);
        EXPECT_EQ(run.exitCode, 0) << run.err;
        EXPECT_NE(run.err.find("has objects but no light"), std::string::npos) << run.err;
    }
    const std::string lit = Write("small.sdl", kSmallScene);
    EXPECT_EQ(Rayfarm("render " + lit + " -o " + Path("b.png") + " -q").err.find("no light"),
              std::string::npos);
}

// The one table (cli/exit_codes.h), printed by --help and kept by every verb.
TEST_F(Cli, EveryVerbExitsWithTheDocumentedCodes) {
    CommandResult help = Rayfarm("--help");
    EXPECT_EQ(help.exitCode, 0);
    for (const char* row : {"Exit codes (every verb):", "  0        done", "  1        the answer",
                            "  2        bad command line", "  3        an input cannot be read",
                            "  4        an output cannot be written", "  5        the farm failed",
                            "  128+N    ended by signal N"}) {
        EXPECT_NE(help.out.find(row), std::string::npos) << row << "\n" << help.out;
    }
    const std::string scene = Write("small.sdl", kSmallScene);
    const std::string broken = Write("broken.sdl", "sphere { center 0 0 0  raduis 1 }\n");
    // 2: the command line.
    EXPECT_EQ(Rayfarm("render " + scene + " -o " + Path("a.png") + " --bogus").exitCode, 2);
    EXPECT_EQ(Rayfarm("render " + scene + " -o " + Path("a.png") + " --spp 0").exitCode, 2);
    EXPECT_EQ(Rayfarm("render " + scene).exitCode, 2);
    EXPECT_EQ(Rayfarm("compare " + Path("a.png")).exitCode, 2);
    EXPECT_EQ(Rayfarm("convert " + scene).exitCode, 2);
    EXPECT_EQ(Rayfarm("trade " + scene + " --bogus").exitCode, 2);
    EXPECT_EQ(Rayfarm("keygen").exitCode, 2);
    EXPECT_EQ(Rayfarm("bundle " + scene + " -o " + Path("x.png")).exitCode, 2);
    EXPECT_EQ(Rayfarm("").exitCode, 2);
    // 3: an input.
    EXPECT_EQ(Rayfarm("render " + broken + " -o " + Path("a.png")).exitCode, 3);
    EXPECT_EQ(Rayfarm("render " + broken + " -o " + Path("a.png") + " --workers 1").exitCode, 3);
    EXPECT_EQ(Rayfarm("convert " + broken + " -o " + Path("b.sdl")).exitCode, 3);
    EXPECT_EQ(Rayfarm("bundle " + broken + " -o " + Path("b.rfb")).exitCode, 3);
    EXPECT_EQ(Rayfarm("compare " + scene + " " + scene).exitCode, 3);
    // 4: an output.
    EXPECT_EQ(
        Rayfarm("render " + scene + " -o " + Path("a.png") + " -q --stats /proc/x.json").exitCode,
        4);
    EXPECT_EQ(Rayfarm("convert " + scene + " -o /proc/x.sdl").exitCode, 4);
    EXPECT_EQ(Rayfarm("bundle " + scene + " -o /proc/x.rfb").exitCode, 4);
    EXPECT_EQ(Rayfarm("trace " + scene + " --pixel 1,1 --bogus").exitCode, 2);
    EXPECT_EQ(Rayfarm("trace " + broken + " --pixel 1,1").exitCode, 3);
    EXPECT_EQ(Rayfarm("serve --bogus").exitCode, 2);
    // 5: the farm. Nobody connects to this endpoint.
    CommandResult lonely =
        Rayfarm("render " + scene + " -o " + Path("a.png") + " -q --listen ipc://" +
                Path("farm.ipc") + " --worker-timeout 0.5");
    EXPECT_EQ(lonely.exitCode, 5) << lonely.err;
}

// The codes of docs/cli.md's table, in its order ("0", "1", ..., "128+N").
std::vector<std::string> DocumentedExitCodes(const std::string& markdown) {
    std::vector<std::string> codes;
    std::istringstream lines(markdown.substr(markdown.find("## Exit codes")));
    std::string line;
    std::getline(lines, line);
    while (std::getline(lines, line) && line.rfind("## ", 0) != 0) {
        static const std::regex row("^\\| ([0-9N+]+) \\|");
        if (std::smatch found; std::regex_search(line, found, row)) codes.push_back(found[1]);
    }
    return codes;
}

// The codes `rayfarm --help` lists under its "Exit codes" heading, in its order.
std::vector<std::string> HelpExitCodes(const std::string& help) {
    std::vector<std::string> codes;
    std::istringstream lines(help.substr(help.find("Exit codes")));
    std::string line;
    static const std::regex row("^  ([0-9N+]+) {2,}");
    while (std::getline(lines, line)) {
        if (std::smatch found; std::regex_search(line, found, row)) codes.push_back(found[1]);
    }
    return codes;
}

// The docs' copy of the table cannot drift from the one the program prints.
TEST_F(Cli, TheDocumentedExitCodesAreTheOnesHelpPrints) {
    const std::vector<std::string> documented = DocumentedExitCodes(Slurp(Source("docs/cli.md")));
    const std::vector<std::string> printed = HelpExitCodes(Rayfarm("--help").out);
    EXPECT_EQ(documented, (std::vector<std::string>{"0", "1", "2", "3", "4", "5", "128+N"}));
    EXPECT_EQ(documented, printed);
}

// A farm of remote workers only: the summary counts their threads, not the zero local ones.
TEST_F(Cli, ARemoteOnlyFarmCountsItsWorkersThreads) {
    const std::string scene = Write("small.sdl", kSmallScene);
    const std::string endpoint = "ipc://" + Path("farm.ipc");
    const std::string command = "timeout 60 " + std::string(RAYFARM_BIN_DIR) +
                                "/rayfarm-worker --once --threads 2 "
                                "--connect " +
                                endpoint + " >/dev/null 2>&1 & worker=$!; timeout 60 " +
                                std::string(RAYFARM_BIN_DIR) + "/rayfarm render " + scene + " -o " +
                                Path("a.png") + " --listen " + endpoint + " --stats " +
                                Path("s.json") + " >" + Path("out") + " 2>" + Path("err") +
                                "; rc=$?; kill $worker 2>/dev/null; wait $worker; exit $rc";
    const int status = std::system(("bash -c '" + command + "'").c_str());
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << Slurp(Path("err"));
    EXPECT_NE(Slurp(Path("out")).find(", 2 threads\n"), std::string::npos) << Slurp(Path("out"));
    EXPECT_EQ(nlohmann::json::parse(Slurp(Path("s.json")))["threads"], 2);
}

TEST_F(Cli, NffRendersAndConvertsToEquivalentSdl) {
    const std::string nff = Source("tests/data/spd/balls-s1.nff");
    ASSERT_EQ(
        Rayfarm("render " + nff + " -o " + Path("nff.exr") + " --width 48 --height 48 --spp 1 -q")
            .exitCode,
        0);
    ASSERT_EQ(Rayfarm("convert " + nff + " -o " + Path("balls.sdl")).exitCode, 0);
    ASSERT_EQ(Rayfarm("render " + Path("balls.sdl") + " -o " + Path("sdl.exr") +
                      " --width 48 --height 48 --spp 1 -q")
                  .exitCode,
              0);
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
    EXPECT_EQ(
        Rayfarm("render out/u/rt.sdl -o out/u/rt.png --width 8 --height 8 -q", inDir).exitCode, 0);
    // An output in the current folder (no folder in its name) works too.
    ASSERT_EQ(Rayfarm("convert scenes/t.sdl -o here.sdl", inDir).exitCode, 0);
    EXPECT_NE(Slurp(Path("here.sdl")).find("\"scenes/textures/c.png\""), std::string::npos)
        << Slurp(Path("here.sdl"));
    const CommandResult missing = Rayfarm("convert scenes/t.sdl -o out/nodir/x.sdl", inDir);
    EXPECT_EQ(missing.exitCode, 4);  // an output that cannot be written
    EXPECT_NE(missing.err.find("out/nodir/x.sdl: cannot write: the folder out/nodir does not "
                               "exist"),
              std::string::npos)
        << missing.err;
}

// A scene in a folder tree becomes one file that renders anywhere, in this process and on a
// farm, to the bytes of the scene itself; a damaged bundle is refused by name.
TEST_F(Cli, ABundleRendersAsItsSceneFromAnywhere) {
    fs::create_directories(dir_ / "scenes" / "textures");
    fs::copy_file(Source("scenes/textures/checker.png"), dir_ / "scenes" / "textures" / "c.png");
    Write("scenes/materials.inc", "material m { kd 1  texture \"textures/c.png\" }\n");
    Write("scenes/t.sdl",
          "include \"materials.inc\"\nimage { width 24  height 16  samples 2 }\n"
          "sphere { center 0 0 -3 radius 1 material m }\nlight { center 0 5 5 }\n");
    const std::string inDir = "cd " + dir_.string() + " &&";
    ASSERT_EQ(Rayfarm("render scenes/t.sdl -o scene.exr -q", inDir).exitCode, 0);
    const CommandResult packed = Rayfarm("bundle scenes/t.sdl -o t.rfb", inDir);
    ASSERT_EQ(packed.exitCode, 0) << packed.err;
    EXPECT_NE(packed.out.find("wrote t.rfb: t.sdl and 2 more files"), std::string::npos)
        << packed.out;
    // No name of this machine's folders travels in the bundle.
    EXPECT_EQ(Slurp(Path("t.rfb")).find(dir_.string()), std::string::npos);
    fs::remove_all(dir_ / "scenes");
    ASSERT_EQ(Rayfarm("render t.rfb -o here.exr -q", inDir).exitCode, 0);
    const CommandResult farm = Rayfarm("render t.rfb -o farm.exr -q --workers 1", inDir);
    ASSERT_EQ(farm.exitCode, 0) << farm.err;
    for (const char* image : {"here.exr", "farm.exr"}) {
        const CommandResult same = Rayfarm("compare scene.exr " + std::string(image), inDir);
        EXPECT_EQ(same.exitCode, 0) << image << ": " << same.out;
    }

    std::string damaged = Slurp(Path("t.rfb"));
    damaged.resize(damaged.size() - 7);
    Write("cut.rfb", damaged);
    const CommandResult cut = Rayfarm("render cut.rfb -o cut.png -q", inDir);
    EXPECT_EQ(cut.exitCode, 3);
    EXPECT_NE(cut.err.find("cut.rfb: the scene bundle is damaged"), std::string::npos) << cut.err;
    EXPECT_FALSE(fs::exists(Path("cut.png")));
}

}  // namespace

// The service's client verbs with no service there: exit 5, naming the URL asked, before
// anything else; a bad command line is 2 and a scene that does not parse 3, as for render.
TEST_F(Cli, ServiceVerbsNameTheUrlTheyCannotReach) {
    const std::string scene = Write("small.sdl", kSmallScene);
    const std::string broken = Write("broken.sdl", "sphere { center 0 0 0  raduis 1 }\n");
    const std::string nobody = "http://127.0.0.1:9";  // discard: nothing listens
    for (const std::string& verb :
         {"submit " + scene + " --server " + nobody, "jobs --server " + nobody,
          "pause 3 --server " + nobody, "resume 3 --server " + nobody,
          "cancel 3 --server " + nobody, "priority 3 7 --server " + nobody,
          "wait 3 -o " + Path("w.png") + " --server " + nobody}) {
        CommandResult run = Rayfarm(verb);
        EXPECT_EQ(run.exitCode, 5) << verb << "\n" << run.err;
        EXPECT_NE(run.err.find("cannot reach the rayfarm service at " + nobody), std::string::npos)
            << run.err;
    }
    CommandResult fromEnvironment = Rayfarm("jobs", "RAYFARM_SERVER=" + nobody);
    EXPECT_NE(fromEnvironment.err.find(nobody), std::string::npos) << fromEnvironment.err;
    EXPECT_EQ(Rayfarm("submit " + broken + " --server " + nobody).exitCode, 3);
    EXPECT_EQ(Rayfarm("submit " + scene + " --spp 0").exitCode, 2);
    EXPECT_EQ(Rayfarm("submit " + scene + " --server ftp://x").exitCode, 2);
    EXPECT_EQ(Rayfarm("wait 3 -o " + Path("w.gif")).exitCode, 2);
    EXPECT_EQ(Rayfarm("pause x").exitCode, 2);
}
