// How the OpenImageIO module is found and what happens when it is not: an ordinary Status
// that names the module, never a crash. (image_test.cpp exercises the formats through it.)
#include "common/image/image_module.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "common/image/image.h"

namespace rayfarm::image {
namespace {

namespace fs = std::filesystem;

bool Contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

TEST(ImageModuleTest, TheBuiltModuleLoadsByPathAndSpeaksThisInterface) {
    Expected<const RayfarmImageApi*> api = LoadImageModule(RAYFARM_IMAGE_MODULE_PATH);
    ASSERT_TRUE(api.ok()) << api.status().message();
    EXPECT_EQ((*api)->abi, uint32_t(RAYFARM_IMAGE_MODULE_ABI));
}

TEST(ImageModuleTest, TheProcessFindsTheModuleByItsBareName) {
    // Through the RUNPATH $ORIGIN/../lib of this test binary (build/tests -> build/lib), the
    // way rayfarm finds it from build/bin or an installed bin/.
    const Expected<const RayfarmImageApi*>& api = ImageModule();
    ASSERT_TRUE(api.ok()) << api.status().message();
}

TEST(ImageModuleTest, AMissingFileIsAnErrorNamingItsPath) {
    const std::string path = "/nonexistent-folder/librayfarm_image_oiio.so";
    Expected<const RayfarmImageApi*> api = LoadImageModule(path);
    ASSERT_FALSE(api.ok());
    EXPECT_TRUE(Contains(api.status().message(), path)) << api.status().message();
    // dlerror()'s reason comes along.
    EXPECT_TRUE(Contains(api.status().message(), "No such file")) << api.status().message();
}

TEST(ImageModuleTest, AFileThatIsNoLibraryIsAnError) {
    const fs::path path =
        fs::temp_directory_path() / ("rayfarm-not-a-module-" + std::to_string(::getpid()) + ".so");
    std::ofstream(path) << "not an ELF file\n";
    Expected<const RayfarmImageApi*> api = LoadImageModule(path.string());
    fs::remove(path);
    ASSERT_FALSE(api.ok());
    EXPECT_TRUE(Contains(api.status().message(), path.string())) << api.status().message();
}

TEST(ImageModuleTest, ALibraryWithoutTheEntryPointIsAnErrorNamingIt) {
    // Any shared library will do; libm is in every process of ours already.
    Expected<const RayfarmImageApi*> api = LoadImageModule("libm.so.6");
    ASSERT_FALSE(api.ok());
    EXPECT_TRUE(Contains(api.status().message(), "libm.so.6")) << api.status().message();
    EXPECT_TRUE(Contains(api.status().message(), RAYFARM_IMAGE_MODULE_ENTRY))
        << api.status().message();
}

// The module is loaded once per process, so a bad override needs a process of its own: the
// "threadsafe" death-test style re-runs this test alone in a fresh child.
TEST(ImageModuleDeathTest, ABadOverrideTurnsEveryCallIntoAnErrorNamingTheModule) {
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    const auto body = [] {
        const std::string module = "/nonexistent-folder/other-module.so";
        ::setenv(kImageModuleVariable, module.c_str(), 1);
        const std::string image = "some/texture.png";
        Expected<Image> read = ReadImage(image);
        Expected<Image> decoded = DecodeImage("bytes", image);
        Expected<std::map<std::string, std::string>> metadata = ReadMetadata(image);
        Image pixel;
        pixel.width = pixel.height = 1;
        pixel.pixels.assign(1, Color(0.5f));
        const std::string out = (fs::temp_directory_path() / "rayfarm-never-written.tif").string();
        Status write = WriteImage(out, pixel, {});
        for (const Status& s : {read.status(), decoded.status(), metadata.status(), write}) {
            const bool namesTarget = Contains(s.message(), image) || Contains(s.message(), out);
            if (s.ok() || !Contains(s.message(), module) || !namesTarget) {
                std::fprintf(stderr, "unexpected: %s\n", s.message().c_str());
                std::exit(1);
            }
        }
        // PNG output needs no module (png_writer.h).
        const std::string png = (fs::temp_directory_path() /
                                 ("rayfarm-no-module-" + std::to_string(::getpid()) + ".png"))
                                    .string();
        const Status pngWrite = WriteImage(png, pixel, {});
        std::remove(png.c_str());
        if (!pngWrite.ok()) std::exit(4);
        // Input checks need no module: an inconsistent image is refused for what it is.
        pixel.pixels.clear();
        const Status bad = WriteImage(out, pixel, {});
        if (!Contains(bad.message(), "pixel count")) std::exit(2);
        std::fprintf(stderr, "%s\n", read.status().message().c_str());
        std::exit(fs::exists(out) ? 3 : 0);
    };
    EXPECT_EXIT(body(), testing::ExitedWithCode(0),
                "cannot read image some/texture.png: cannot load the image module "
                "/nonexistent-folder/other-module.so: .*No such file");
}

}  // namespace
}  // namespace rayfarm::image
