// PNG output written with libpng (png_writer.cpp) must read back through the OpenImageIO
// module exactly as the module's own PNGs do, and writing it must not load the module.
#include "common/image/png_writer.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "common/image/image.h"
#include "common/image/image_module.h"

namespace rayfarm::image {
namespace {

namespace fs = std::filesystem;

class PngWriterTest : public ::testing::Test {
protected:
    void SetUp() override {
        static std::atomic<int> counter{0};
        dir_ =
            fs::temp_directory_path() / ("rayfarm_png_writer_test_" + std::to_string(::getpid()) +
                                         "_" + std::to_string(counter++));
        fs::create_directories(dir_);
    }
    void TearDown() override {
        std::error_code ignored;
        fs::permissions(dir_ / "locked", fs::perms::owner_all, ignored);
        fs::remove_all(dir_, ignored);
    }
    std::string PathOf(const std::string& name) const { return (dir_ / name).string(); }
    std::vector<std::string> FilesIn(const fs::path& folder) const {
        std::vector<std::string> names;
        for (const auto& entry : fs::directory_iterator(folder)) {
            names.push_back(entry.path().filename().string());
        }
        return names;
    }

    fs::path dir_;
};

// Values over the whole 8-bit range and beyond it (clamped), with NaN and infinities, from a
// fixed seed.
Image RandomImage(int width, int height, uint64_t seed) {
    Image image;
    image.width = width;
    image.height = height;
    image.pixels.resize(size_t(width) * size_t(height));
    uint64_t state = seed;
    const auto next = [&state] {
        // splitmix64 (Steele, Lea, Flood 2014): a fixed, portable sequence for test data.
        uint64_t z = (state += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    };
    for (Color& p : image.pixels) {
        for (int c = 0; c < 3; ++c) p[c] = float(next() >> 40) / float(1 << 24) * 1.2f - 0.1f;
    }
    image.pixels[0] =
        Color(std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
              -std::numeric_limits<float>::infinity());
    return image;
}

std::string ReadBytes(const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    std::ostringstream bytes;
    bytes << file.rdbuf();
    return bytes.str();
}

// What the module's callbacks report, for calling it directly.
struct ModuleErrors {
    std::string message;
};

RayfarmImageSink ErrorSink(ModuleErrors& errors) {
    RayfarmImageSink sink{};
    sink.context = &errors;
    sink.error = [](void* context, const char* message) {
        static_cast<ModuleErrors*>(context)->message = message;
    };
    return sink;
}

// Writes `path` through the OpenImageIO module, the way every PNG was written before.
void WriteWithModule(const std::string& path, const Image& image, const WriteOptions& options) {
    Expected<const RayfarmImageApi*> api = LoadImageModule(RAYFARM_IMAGE_MODULE_PATH);
    ASSERT_TRUE(api.ok()) << api.status().message();
    std::vector<const char*> keys;
    std::vector<const char*> values;
    for (const auto& [key, value] : options.metadata) {
        keys.push_back(key.c_str());
        values.push_back(value.c_str());
    }
    ModuleErrors errors;
    const RayfarmImageSink sink = ErrorSink(errors);
    const int transfer =
        options.transfer == Transfer::kLinear ? kRayfarmTransferLinear : kRayfarmTransferSrgb;
    ASSERT_EQ((*api)->write(path.c_str(), image.width, image.height, &image.pixels[0][0], transfer,
                            keys.data(), values.data(), keys.size(), &sink),
              1)
        << errors.message;
}

TEST(PngPathTest, OnlyThePngExtensionInAnyCase) {
    EXPECT_TRUE(IsPngPath("out.png"));
    EXPECT_TRUE(IsPngPath("renders/OUT.PNG"));
    EXPECT_TRUE(IsPngPath("a.b/c.Png"));
    EXPECT_FALSE(IsPngPath("out.png.tif"));
    EXPECT_FALSE(IsPngPath("png"));
    EXPECT_FALSE(IsPngPath("out.pngx"));
    EXPECT_FALSE(IsPngPath("out.exr"));
}

TEST_F(PngWriterTest, DecodesToExactlyWhatTheModulesPngDecodesTo) {
    const Image image = RandomImage(67, 41, 7);
    WriteOptions options;
    options.metadata = {{"Software", "rayfarm test"}, {"rayfarm:scene", "scenes/a.sdl"}};
    for (const Transfer transfer : {Transfer::kSrgb, Transfer::kLinear}) {
        options.transfer = transfer;
        const std::string name = transfer == Transfer::kSrgb ? "srgb" : "linear";
        const std::string native = PathOf(name + "-native.png");
        const std::string module = PathOf(name + "-module.png");
        ASSERT_TRUE(WriteImage(native, image, options).ok());
        WriteWithModule(module, image, options);

        Expected<Image> fromNative = ReadImage(native);
        Expected<Image> fromModule = ReadImage(module);
        ASSERT_TRUE(fromNative.ok()) << fromNative.status().message();
        ASSERT_TRUE(fromModule.ok()) << fromModule.status().message();
        ASSERT_EQ(fromNative->width, image.width);
        ASSERT_EQ(fromNative->height, image.height);
        ASSERT_EQ(fromNative->pixels.size(), fromModule->pixels.size());
        size_t differing = 0;
        for (size_t i = 0; i < image.pixels.size(); ++i) {
            for (int c = 0; c < 3; ++c) {
                // Bit for bit: the same code values, decoded by the same curve.
                const float a = fromNative->pixels[i][c];
                const float b = fromModule->pixels[i][c];
                if (std::memcmp(&a, &b, sizeof(float)) != 0) ++differing;
            }
        }
        EXPECT_EQ(differing, 0u) << name;

        // The colour space the module reports, and every other attribute, are the same too.
        Expected<std::map<std::string, std::string>> nativeMeta = ReadMetadata(native);
        Expected<std::map<std::string, std::string>> moduleMeta = ReadMetadata(module);
        ASSERT_TRUE(nativeMeta.ok()) << nativeMeta.status().message();
        ASSERT_TRUE(moduleMeta.ok()) << moduleMeta.status().message();
        EXPECT_EQ(*nativeMeta, *moduleMeta) << name;
        EXPECT_EQ(nativeMeta->at("oiio:ColorSpace"),
                  transfer == Transfer::kSrgb ? "sRGB" : "linear");
    }
}

TEST_F(PngWriterTest, MetadataRoundTripsWithNonAsciiAndLongValues) {
    std::string longValue;
    while (longValue.size() < 10240) {
        longValue += "line " + std::to_string(longValue.size()) + ": spp=64 depth=8\n";
    }
    WriteOptions options;
    options.metadata = {{"rayfarm:scene", "sc\xc3\xa8nes/\xe6\x97\xa5\xe6\x9c\xac/teapot.nff"},
                        {"rayfarm:settings", longValue},
                        {"Software", "rayfarm 0.1.0"},
                        {"empty", ""}};
    const std::string path = PathOf("meta.png");
    ASSERT_TRUE(WriteImage(path, RandomImage(5, 3, 1), options).ok());
    Expected<std::map<std::string, std::string>> metadata = ReadMetadata(path);
    ASSERT_TRUE(metadata.ok()) << metadata.status().message();
    for (const auto& [key, value] : options.metadata) {
        ASSERT_TRUE(metadata->count(key)) << "lost " << key;
        EXPECT_EQ(metadata->at(key), value) << key;
    }
    // Only the non-ASCII value needs iTXt; the others stay tEXt, which every reader knows.
    const std::string bytes = ReadBytes(path);
    EXPECT_NE(bytes.find("iTXtrayfarm:scene"), std::string::npos);
    EXPECT_NE(bytes.find("tEXtrayfarm:settings"), std::string::npos);
    EXPECT_NE(bytes.find("tEXtSoftware"), std::string::npos);
}

TEST_F(PngWriterTest, AKeyThatIsNoPngKeywordIsRefusedNamingTheFile) {
    for (const std::string& key :
         {std::string(), std::string(80, 'k'), std::string(" lead"), std::string("two  spaces"),
          std::string("tab\there"), std::string("caf\xc3\xa9")}) {
        WriteOptions options;
        options.metadata[key] = "value";
        const std::string path = PathOf("key.png");
        const Status status = WriteImage(path, RandomImage(2, 2, 3), options);
        ASSERT_FALSE(status.ok()) << key;
        EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
        EXPECT_NE(status.message().find("PNG keyword"), std::string::npos) << status.message();
        EXPECT_TRUE(FilesIn(dir_).empty());
    }
    WriteOptions longest;
    longest.metadata[std::string(79, 'k')] = "fits";
    EXPECT_TRUE(WriteImage(PathOf("longest.png"), RandomImage(2, 2, 3), longest).ok());
}

TEST_F(PngWriterTest, TheSameImageGivesTheSameBytes) {
    const Image image = RandomImage(33, 17, 11);
    WriteOptions options;
    options.metadata = {{"rayfarm:scene", "x.sdl"}, {"rayfarm:settings", "spp=4"}};
    ASSERT_TRUE(WriteImage(PathOf("a.png"), image, options).ok());
    ASSERT_TRUE(WriteImage(PathOf("b.PNG"), image, options).ok());
    const std::string a = ReadBytes(PathOf("a.png"));
    EXPECT_GT(a.size(), 33u * 17u);
    EXPECT_EQ(a, ReadBytes(PathOf("b.PNG")));
}

// Root may write anywhere whatever the mode bits say; running as another effective user for
// the write makes the folder's 0555 apply to this test too.
class EffectiveUser {
public:
    EffectiveUser() : switched_(::geteuid() == 0 && ::seteuid(kNobody) == 0) {}
    ~EffectiveUser() {
        // Later tests would run as the wrong user; better to stop here.
        if (switched_ && ::seteuid(0) != 0) std::abort();
    }
    EffectiveUser(const EffectiveUser&) = delete;
    EffectiveUser& operator=(const EffectiveUser&) = delete;

private:
    static constexpr uid_t kNobody = 65534;
    bool switched_;
};

TEST_F(PngWriterTest, AnUnwritableFolderIsAnErrorNamingTheFileAndLeavesNothing) {
    const fs::path locked = dir_ / "locked";
    fs::create_directories(locked);
    fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                fs::perms::group_exec | fs::perms::others_read |
                                fs::perms::others_exec);
    const std::string path = (locked / "out.png").string();
    Status status = Status::Ok();
    {
        const EffectiveUser nobody;
        status = WriteImage(path, RandomImage(4, 4, 5), {});
    }
    ASSERT_FALSE(status.ok());
    EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
    EXPECT_NE(status.message().find("Permission denied"), std::string::npos) << status.message();
    EXPECT_TRUE(FilesIn(locked).empty());
}

// A write that fails halfway (here: the file size limit, which holds for root too) goes
// through libpng's error path, the longjmp, and must still remove the temporary file.
TEST_F(PngWriterTest, AWriteThatFailsHalfwayLeavesNothing) {
    rlimit saved{};
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
    // Without this, exceeding the limit kills the process with SIGXFSZ.
    const auto previous = std::signal(SIGXFSZ, SIG_IGN);
    rlimit small = saved;
    small.rlim_cur = 2000;
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
    // Random pixels do not compress: ~30 kB, far past the limit.
    const std::string path = PathOf("big.png");
    const Status status = WriteImage(path, RandomImage(100, 100, 9), {});
    ::setrlimit(RLIMIT_FSIZE, &saved);
    std::signal(SIGXFSZ, previous);
    ASSERT_FALSE(status.ok());
    EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
    EXPECT_NE(status.message().find("File too large"), std::string::npos) << status.message();
    EXPECT_TRUE(FilesIn(dir_).empty());
    // And the next write, in the same process, is fine.
    ASSERT_TRUE(WriteImage(path, RandomImage(100, 100, 9), {}).ok());
}

bool ModuleIsMapped() {
    std::ifstream maps("/proc/self/maps");
    std::string line;
    while (std::getline(maps, line)) {
        if (line.find(kImageModuleFile) != std::string::npos) return true;
    }
    return false;
}

// The property PNG output exists for: a process that writes one never loads the module (this
// test binary links OpenImageIO itself to inspect files, so the module is what tells). A fresh
// process ("threadsafe" re-runs this test alone) so that no earlier test has loaded it.
TEST(PngWriterDeathTest, WritingAPngDoesNotLoadTheImageModule) {
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    const auto body = [] {
        if (ModuleIsMapped()) std::exit(2);
        const std::string path = (fs::temp_directory_path() /
                                  ("rayfarm-png-no-module-" + std::to_string(::getpid()) + ".png"))
                                     .string();
        Image image = RandomImage(8, 8, 2);
        const Status status = WriteImage(path, image, {});
        const bool written = fs::exists(path);
        std::error_code ignored;
        fs::remove(path, ignored);
        if (!status.ok() || !written) std::exit(3);
        if (ModuleIsMapped()) std::exit(4);
        // The control: another format does load it, so the check above can fail.
        const std::string tiff = path + ".tif";
        const Status other = WriteImage(tiff, image, {});
        fs::remove(tiff, ignored);
        std::exit(other.ok() && ModuleIsMapped() ? 0 : 5);
    };
    EXPECT_EXIT(body(), testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace rayfarm::image
