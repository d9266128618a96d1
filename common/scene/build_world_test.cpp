// BuildWorld and DecodeTexture: a parsed scene becomes a world in render space, its textures
// decoded once through the FileSource.
#include "common/scene/build_world.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "common/image/image.h"
#include "common/image/srgb.h"

namespace rayfarm::scene {
namespace {

namespace fs = std::filesystem;

// Texel (i, j) of a 4 x 2 texture sits at its centre here.
Vec2 CentreOf(int i, int j) { return Vec2((float(i) + 0.5f) / 4.0f, (float(j) + 0.5f) / 2.0f); }

// Counts the reads of each file it serves.
class CountingFileSource : public MemoryFileSource {
public:
    using MemoryFileSource::MemoryFileSource;
    Expected<std::string> Read(const std::string& resolved) override {
        ++reads[resolved];
        return MemoryFileSource::Read(resolved);
    }
    std::map<std::string, int> reads;
};

// The bytes of a 2 x 1 PNG: a red texel, then a blue one.
std::string TwoTexelPng() {
    const fs::path dir =
        fs::temp_directory_path() / ("rayfarm_build_world_png_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string path = (dir / "two.png").string();
    image::Image source;
    source.width = 2;
    source.height = 1;
    source.pixels.emplace_back(1.0f, 0.0f, 0.0f);
    source.pixels.emplace_back(0.0f, 0.0f, 1.0f);
    EXPECT_TRUE(image::WriteImage(path, source, {}).ok());
    std::ifstream file(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    std::error_code ignored;
    fs::remove_all(dir, ignored);
    return bytes;
}

TEST(BuildWorld, MovesTheEyeToTheOriginInDoublePrecision) {
    Scene s;
    s.camera.eye = Vec3d(1e7, 2.5, -3);
    s.camera.lookAt = Vec3d(1e7, 2.5, -4);
    s.camera.up = Vec3d(0, 2, 0);
    s.camera.verticalFovDegrees = 33;
    s.spheres.push_back({Vec3d(1e7 + 0.25, 2.5, -5), 0.5, 0});
    s.lights.push_back({Vec3d(1e7, 4.5, -3), 0.1, Vec3d(1.0)});
    MemoryFileSource files({});
    Expected<render::World> world = BuildWorld(s, files);
    ASSERT_TRUE(world.ok()) << world.status().message();
    EXPECT_EQ(world->renderFromWorldOffset, s.camera.eye);
    EXPECT_EQ(world->camera.lookAt, Vec3d(0, 0, -1));
    EXPECT_EQ(world->camera.up, s.camera.up);
    EXPECT_EQ(world->camera.verticalFovDegrees, 33);
    ASSERT_EQ(world->lights.size(), 1u);
    EXPECT_EQ(world->lights[0].center, Vec3(0, 2, 0));
    // A scene without materials still has the default one for its primitives to name.
    EXPECT_EQ(world->materials.size(), 1u);
}

TEST(BuildWorld, DecodesATextureOnceHoweverManyMaterialsShareIt) {
    Scene s;
    for (TextureWrap wrap : {TextureWrap::kRepeat, TextureWrap::kClamp}) {
        Material m;
        m.texture = TextureRef{"textures/two.png", wrap, Vec2d(2, 3), Vec2d(0.5, 0)};
        s.materials.push_back(m);
    }
    CountingFileSource files(
        std::map<std::string, std::string>{{"textures/two.png", TwoTexelPng()}});
    Expected<render::World> world = BuildWorld(s, files);
    ASSERT_TRUE(world.ok()) << world.status().message();
    EXPECT_EQ(files.reads["textures/two.png"], 1);
    ASSERT_EQ(world->textures.size(), 1u);
    ASSERT_EQ(world->materials.size(), 2u);
    EXPECT_EQ(world->materials[0].texture, 0);
    EXPECT_EQ(world->materials[1].texture, 0);
    EXPECT_EQ(world->materials[0].wrap, render::TextureWrap::kRepeat);
    EXPECT_EQ(world->materials[1].wrap, render::TextureWrap::kClamp);
    EXPECT_EQ(world->materials[1].textureScale, Vec2(2, 3));
    EXPECT_EQ(world->materials[1].textureOffset, Vec2(0.5f, 0));
    const render::Texture& texture = world->textures[0];
    EXPECT_EQ(texture.Lookup(Vec2(0.25f, 0.5f), render::TextureWrap::kClamp), Color(1, 0, 0));
    EXPECT_EQ(texture.Lookup(Vec2(0.75f, 0.5f), render::TextureWrap::kClamp), Color(0, 0, 1));
}

TEST(BuildWorld, AMissingTextureIsAnErrorNamingIt) {
    Scene s;
    Material m;
    m.texture = TextureRef{"textures/gone.png"};
    s.materials.push_back(m);
    MemoryFileSource files({});
    Expected<render::World> world = BuildWorld(s, files);
    ASSERT_FALSE(world.ok());
    EXPECT_NE(world.status().message().find("textures/gone.png"), std::string::npos);
}

TEST(BuildWorld, APositionBeyondFloatRelativeToTheEyeIsAnErrorNamingIt) {
    Scene s;
    s.camera.eye = Vec3d(-3e38, 0, 0);
    s.camera.lookAt = Vec3d(0, 0, 0);
    s.spheres.push_back({Vec3d(3e38, 0, 0), 1, 0});
    MemoryFileSource files({});
    Expected<render::World> world = BuildWorld(s, files);
    ASSERT_FALSE(world.ok());
    EXPECT_NE(world.status().message().find("sphere 1"), std::string::npos);
}

TEST(DecodeTexture, DecodesAnEightBitPngToLinearValues) {
    const fs::path dir =
        fs::temp_directory_path() / ("rayfarm_build_world_test_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string path = (dir / "texture.png").string();

    // Values on the 8-bit sRGB grid survive exactly; the file holds the encoded codes.
    image::Image source;
    source.width = 4;
    source.height = 2;
    for (int k = 0; k < 8; ++k) {
        source.pixels.emplace_back(image::SrgbToLinear(float(k * 30) / 255.0f),
                                   image::SrgbToLinear(float(255 - k * 30) / 255.0f),
                                   image::SrgbToLinear(188.0f / 255.0f));
    }
    ASSERT_TRUE(image::WriteImage(path, source, {}).ok());
    std::ifstream file(path, std::ios::binary | std::ios::ate);
    std::string bytes(static_cast<size_t>(file.tellg()), '\0');
    file.seekg(0);
    file.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    file.close();
    std::error_code ignored;
    fs::remove_all(dir, ignored);

    Expected<render::Texture> texture = DecodeTexture(bytes, "textures/texture.png");
    ASSERT_TRUE(texture.ok()) << texture.status().message();
    ASSERT_EQ(texture->width(), 4);
    ASSERT_EQ(texture->height(), 2);
    for (int j = 0; j < 2; ++j) {
        for (int i = 0; i < 4; ++i) {
            EXPECT_EQ(texture->Lookup(CentreOf(i, j), render::TextureWrap::kClamp),
                      source.pixels[size_t(j * 4 + i)]);
        }
    }
    // Code 188 (0.737 encoded) is linear 0.503: linearised, not the raw code over 255.
    EXPECT_NEAR(texture->Lookup(CentreOf(0, 0), render::TextureWrap::kClamp).b, 0.5029f, 1e-4f);
}

TEST(DecodeTexture, ErrorsNameTheTexture) {
    Expected<render::Texture> texture =
        DecodeTexture("definitely not a png", "textures/broken.png");
    ASSERT_FALSE(texture.ok());
    EXPECT_NE(texture.status().message().find("textures/broken.png"), std::string::npos);
}

}  // namespace
}  // namespace rayfarm::scene
