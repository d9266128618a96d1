#include "common/image/image.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "common/image/srgb.h"

namespace rayfarm::image {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test, removed afterwards.
class ImageFileTest : public ::testing::Test {
protected:
    void SetUp() override {
        static std::atomic<int> counter{0};
        dir_ = fs::temp_directory_path() / ("rayfarm_image_test_" + std::to_string(::getpid()) +
                                            "_" + std::to_string(counter++));
        fs::create_directories(dir_);
    }
    void TearDown() override {
        std::error_code ignored;
        fs::remove_all(dir_, ignored);
    }
    std::string PathOf(const std::string& name) const { return (dir_ / name).string(); }
    std::vector<std::string> FilesInDir() const {
        std::vector<std::string> names;
        for (const auto& entry : fs::directory_iterator(dir_)) {
            names.push_back(entry.path().filename().string());
        }
        return names;
    }

    fs::path dir_;
};

Image MakeImage(int width, int height) {
    Image image;
    image.width = width;
    image.height = height;
    image.pixels.assign(size_t(width) * size_t(height), Color(0.0f));
    return image;
}

// A deterministic spread of values in [0, 1] over all channels.
Image Ramp(int width, int height) {
    Image image = MakeImage(width, height);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const float u = (float(x) + 0.37f) / float(width);
            const float v = (float(y) + 0.71f) / float(height);
            image.at(x, y) = Color(u, v, 0.8f * u * v + 0.1f);
        }
    }
    return image;
}

std::string ReadBytes(const std::string& path) {
    std::ifstream file(path, std::ios::binary | std::ios::ate);
    std::string bytes(static_cast<size_t>(file.tellg()), '\0');
    file.seekg(0);
    file.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return bytes;
}

void WriteBytes(const std::string& path, const std::string& bytes) {
    std::ofstream file(path, std::ios::binary);
    file << bytes;
}

// The raw 8-bit code values of a file, read without our conversion.
std::vector<uint8_t> RawCodes(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    EXPECT_TRUE(in) << OIIO::geterror();
    if (!in) return {};
    const OIIO::ImageSpec& spec = in->spec();
    std::vector<uint8_t> codes(size_t(spec.width) * spec.height * spec.nchannels);
    EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, codes.data()));
    return codes;
}

OIIO::ImageSpec FileSpec(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    EXPECT_TRUE(in) << OIIO::geterror();
    return in ? in->spec() : OIIO::ImageSpec();
}

TEST(SrgbTest, MatchesThePiecewiseCurve) {
    EXPECT_EQ(LinearToSrgb(0.0f), 0.0f);
    EXPECT_FLOAT_EQ(LinearToSrgb(1.0f), 1.0f);
    EXPECT_FLOAT_EQ(SrgbToLinear(1.0f), 1.0f);
    // The linear toe: 12.92 x below 0.0031308.
    EXPECT_FLOAT_EQ(LinearToSrgb(0.002f), 0.002f * 12.92f);
    EXPECT_FLOAT_EQ(SrgbToLinear(0.03f), 0.03f / 12.92f);
    // Mid grey: 0.5 linear encodes to 0.7354 (a 2.2 gamma would give 0.7297).
    EXPECT_NEAR(LinearToSrgb(0.5f), 0.735357, 1e-6);
    for (int code = 0; code < 256; ++code) {
        const float unit = float(code) / 255.0f;
        EXPECT_NEAR(LinearToSrgb(SrgbToLinear(unit)), unit, 1e-6) << code;
    }
}

TEST_F(ImageFileTest, PngValuesOnTheEightBitGridRoundTripExactly) {
    Image image = MakeImage(256, 2);
    for (int x = 0; x < 256; ++x) {
        const float linear = SrgbToLinear(float(x) / 255.0f);
        const float other = SrgbToLinear(float(255 - x) / 255.0f);
        image.at(x, 0) = Color(linear, other, linear);
        image.at(x, 1) = Color(other, linear, SrgbToLinear(float((x * 7) % 256) / 255.0f));
    }
    const std::string path = PathOf("grid.png");
    ASSERT_TRUE(WriteImage(path, image, {}).ok());
    Expected<Image> read = ReadImage(path);
    ASSERT_TRUE(read.ok()) << read.status().message();
    ASSERT_EQ(read->width, 256);
    ASSERT_EQ(read->height, 2);
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        EXPECT_EQ(read->pixels[i], image.pixels[i]) << i;
    }
}

TEST_F(ImageFileTest, PngValuesSurviveWithinHalfACode) {
    const Image image = Ramp(37, 23);
    const std::string path = PathOf("ramp.png");
    ASSERT_TRUE(WriteImage(path, image, {}).ok());
    Expected<Image> read = ReadImage(path);
    ASSERT_TRUE(read.ok()) << read.status().message();
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            // Rounding to nearest: within half a code of the encoded value (in linear terms
            // up to 2.4 / 1.055 times that near white, the slope of the curve there).
            EXPECT_NEAR(LinearToSrgb(read->pixels[i][c]), LinearToSrgb(image.pixels[i][c]),
                        0.5 / 255.0 + 1e-6);
        }
    }
}

TEST_F(ImageFileTest, LinearAndSrgbTransfersGiveTheExpectedCodes) {
    Image image = MakeImage(1, 1);
    image.at(0, 0) = Color(0.5f, 0.0f, 1.0f);
    const std::string srgbPath = PathOf("srgb.png");
    const std::string linearPath = PathOf("linear.png");
    ASSERT_TRUE(WriteImage(srgbPath, image, {Transfer::kSrgb, {}}).ok());
    ASSERT_TRUE(WriteImage(linearPath, image, {Transfer::kLinear, {}}).ok());

    // 0.5 linear is 0.7354 encoded, 187.5 -> 188; linear storage gives 127.5 -> 128.
    EXPECT_EQ(RawCodes(srgbPath), (std::vector<uint8_t>{188, 0, 255}));
    EXPECT_EQ(RawCodes(linearPath), (std::vector<uint8_t>{128, 0, 255}));
    EXPECT_EQ(FileSpec(srgbPath).get_string_attribute("oiio:ColorSpace"), "sRGB");
    EXPECT_EQ(FileSpec(linearPath).get_string_attribute("oiio:ColorSpace"), "linear");

    // Reading honours the tag: the linear file's code 128 is 128/255, not linearised.
    Expected<Image> linear = ReadImage(linearPath);
    ASSERT_TRUE(linear.ok()) << linear.status().message();
    EXPECT_FLOAT_EQ(linear->at(0, 0).r, 128.0f / 255.0f);
    Expected<Image> srgb = ReadImage(srgbPath);
    ASSERT_TRUE(srgb.ok()) << srgb.status().message();
    EXPECT_FLOAT_EQ(srgb->at(0, 0).r, SrgbToLinear(188.0f / 255.0f));
}

TEST_F(ImageFileTest, EightBitClampsAndSurvivesNonFiniteValues) {
    Image image = MakeImage(5, 1);
    image.at(0, 0) = Color(2.0f, -1.0f, 0.25f);
    image.at(1, 0) = Color(std::numeric_limits<float>::quiet_NaN());
    image.at(2, 0) = Color(std::numeric_limits<float>::infinity());
    image.at(3, 0) = Color(-std::numeric_limits<float>::infinity());
    image.at(4, 0) = Color(1.0f, 0.0f, 0.5f);
    const std::string path = PathOf("clamped.png");
    ASSERT_TRUE(WriteImage(path, image, {Transfer::kLinear, {}}).ok());
    EXPECT_EQ(RawCodes(path),
              (std::vector<uint8_t>{255, 0, 64, 0, 0, 0, 255, 255, 255, 0, 0, 0, 255, 0, 128}));
}

TEST_F(ImageFileTest, ExrKeepsExactFloats) {
    Image image = MakeImage(4, 3);
    const float values[] = {0.0f,  1.0f,        -2.5f,  1e-30f,      123456.789f, 0.1f,
                            1e30f, 3.14159265f, 0.333f, 1.0f / 3.0f, 65504.5f,    -0.0f,
                            7e-5f, 0.5f,        2e9f,   1.00000012f, 42.0f,       1e-8f};
    size_t k = 0;
    for (Color& p : image.pixels) {
        for (int c = 0; c < 3; ++c) p[c] = values[k++ % std::size(values)];
    }
    const std::string path = PathOf("exact.exr");
    ASSERT_TRUE(WriteImage(path, image, {}).ok());
    // Stored as 32-bit float, not half.
    EXPECT_EQ(FileSpec(path).format, OIIO::TypeDesc::FLOAT);
    Expected<Image> read = ReadImage(path);
    ASSERT_TRUE(read.ok()) << read.status().message();
    ASSERT_EQ(read->pixels.size(), image.pixels.size());
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        EXPECT_EQ(read->pixels[i], image.pixels[i]) << i;
    }
}

TEST_F(ImageFileTest, ExrAndHdrDoNotCrashOnNonFiniteValues) {
    Image image = MakeImage(3, 1);
    image.at(0, 0) = Color(std::numeric_limits<float>::quiet_NaN(), 1.0f, 0.5f);
    image.at(1, 0) = Color(std::numeric_limits<float>::infinity(), -1.0f, 2.0f);
    image.at(2, 0) = Color(0.25f);
    ASSERT_TRUE(WriteImage(PathOf("odd.exr"), image, {}).ok());
    ASSERT_TRUE(WriteImage(PathOf("odd.hdr"), image, {}).ok());
    Expected<Image> exr = ReadImage(PathOf("odd.exr"));
    ASSERT_TRUE(exr.ok()) << exr.status().message();
    EXPECT_TRUE(std::isnan(exr->at(0, 0).r));
    EXPECT_TRUE(std::isinf(exr->at(1, 0).r));
    Expected<Image> hdr = ReadImage(PathOf("odd.hdr"));
    ASSERT_TRUE(hdr.ok()) << hdr.status().message();
    for (const Color& p : hdr->pixels) {
        for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(p[c]));
    }
    EXPECT_NEAR(hdr->at(2, 0).g, 0.25f, 1e-6);
}

TEST_F(ImageFileTest, TiffIsSixteenBitAndRoundTripsClosely) {
    const Image image = Ramp(19, 11);
    const std::string path = PathOf("ramp.tif");
    ASSERT_TRUE(WriteImage(path, image, {}).ok());
    const OIIO::ImageSpec spec = FileSpec(path);
    EXPECT_EQ(spec.format, OIIO::TypeDesc::UINT16);
    EXPECT_EQ(spec.get_string_attribute("oiio:ColorSpace"), "sRGB");
    Expected<Image> read = ReadImage(path);
    ASSERT_TRUE(read.ok()) << read.status().message();
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(LinearToSrgb(read->pixels[i][c]), LinearToSrgb(image.pixels[i][c]),
                        0.5 / 65535.0 + 1e-6);
        }
    }

    // TIFF has no tag for "linear": such a file comes back untagged, and untagged 16-bit
    // TIFF is read as linear.
    const std::string linearPath = PathOf("linear.tiff");
    ASSERT_TRUE(WriteImage(linearPath, image, {Transfer::kLinear, {}}).ok());
    EXPECT_EQ(FileSpec(linearPath).get_string_attribute("oiio:ColorSpace"), "");
    Expected<Image> linear = ReadImage(linearPath);
    ASSERT_TRUE(linear.ok()) << linear.status().message();
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(linear->pixels[i][c], image.pixels[i][c], 0.5 / 65535.0 + 1e-7);
        }
    }
}

TEST_F(ImageFileTest, HdrRoundTripsWithinRgbePrecision) {
    Image image = Ramp(13, 7);
    for (Color& p : image.pixels) p *= 40.0f;  // beyond [0, 1]: it stays linear
    const std::string path = PathOf("ramp.hdr");
    ASSERT_TRUE(WriteImage(path, image, {}).ok());
    Expected<Image> read = ReadImage(path);
    ASSERT_TRUE(read.ok()) << read.status().message();
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        // RGBE shares one exponent over an 8-bit mantissa per channel: error is relative to
        // the largest channel of the pixel.
        const float largest = std::max({image.pixels[i].r, image.pixels[i].g, image.pixels[i].b});
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(read->pixels[i][c], image.pixels[i][c], largest / 128.0f) << i;
        }
    }
}

TEST_F(ImageFileTest, JpegRoundTripsApproximately) {
    const Image image = Ramp(32, 32);
    const std::string path = PathOf("ramp.jpg");
    ASSERT_TRUE(WriteImage(path, image, {}).ok());
    Expected<Image> read = ReadImage(path);
    ASSERT_TRUE(read.ok()) << read.status().message();
    ASSERT_EQ(read->width, 32);
    double sumError = 0;
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        for (int c = 0; c < 3; ++c) sumError += std::abs(read->pixels[i][c] - image.pixels[i][c]);
    }
    EXPECT_LT(sumError / double(image.pixels.size() * 3), 0.03);
}

// PNG and EXR keep any attribute; TIFF and JPEG get ours packed in ImageDescription. (Radiance
// HDR keeps no text at all.)
TEST_F(ImageFileTest, MetadataSurvivesInPngExrTiffAndJpeg) {
    WriteOptions options;
    options.metadata = {{"rayfarm:scene", "scenes/cornell.sdl sha256=ab12"},
                        {"rayfarm:settings", "{\"spp\": 64,\n \"depth\": 5} \\"},
                        {"Software", "rayfarm 0.1.0"}};
    for (const std::string& name :
         std::vector<std::string>{"meta.png", "meta.exr", "meta.tif", "meta.jpg"}) {
        const std::string path = PathOf(name);
        ASSERT_TRUE(WriteImage(path, Ramp(4, 4), options).ok()) << name;
        Expected<std::map<std::string, std::string>> metadata = ReadMetadata(path);
        ASSERT_TRUE(metadata.ok()) << metadata.status().message();
        for (const auto& [key, value] : options.metadata) {
            ASSERT_TRUE(metadata->count(key)) << name << " lost " << key;
            EXPECT_EQ(metadata->at(key), value) << name << " " << key;
        }
    }
}

TEST_F(ImageFileTest, WritingIntoAMissingFolderFailsAndLeavesNothing) {
    const std::string path = PathOf("no/such/folder/out.png");
    const Status status = WriteImage(path, Ramp(4, 4), {});
    ASSERT_FALSE(status.ok());
    EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
    EXPECT_NE(status.message().find("does not exist"), std::string::npos);
    EXPECT_FALSE(fs::exists(PathOf("no")));
    EXPECT_TRUE(FilesInDir().empty());
}

TEST_F(ImageFileTest, UnknownFormatFailsNamingTheFile) {
    const std::string path = PathOf("out.notaformat");
    const Status status = WriteImage(path, Ramp(4, 4), {});
    ASSERT_FALSE(status.ok());
    EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
    EXPECT_TRUE(FilesInDir().empty());
}

TEST_F(ImageFileTest, SuccessfulWritesLeaveOnlyTheTargetAndReplaceIt) {
    const std::string path = PathOf("out.png");
    ASSERT_TRUE(WriteImage(path, MakeImage(2, 2), {}).ok());
    Image white = MakeImage(3, 1);
    for (Color& p : white.pixels) p = Color(1.0f);
    ASSERT_TRUE(WriteImage(path, white, {}).ok());
    EXPECT_EQ(FilesInDir(), std::vector<std::string>{"out.png"});
    Expected<Image> read = ReadImage(path);
    ASSERT_TRUE(read.ok()) << read.status().message();
    EXPECT_EQ(read->width, 3);
    EXPECT_EQ(read->at(2, 0), Color(1.0f));
}

TEST_F(ImageFileTest, InconsistentImageIsRefused) {
    Image image = MakeImage(4, 4);
    image.pixels.pop_back();
    const std::string path = PathOf("bad.png");
    const Status status = WriteImage(path, image, {});
    ASSERT_FALSE(status.ok());
    EXPECT_NE(status.message().find(path), std::string::npos);
    EXPECT_TRUE(FilesInDir().empty());
}

TEST_F(ImageFileTest, ReadingAMissingFileFailsNamingIt) {
    const std::string path = PathOf("missing.png");
    Expected<Image> read = ReadImage(path);
    ASSERT_FALSE(read.ok());
    EXPECT_NE(read.status().message().find(path), std::string::npos) << read.status().message();
}

TEST_F(ImageFileTest, ReadingACorruptFileFailsNamingIt) {
    // A PNG signature followed by garbage, and a valid PNG cut in half.
    const std::string garbage = PathOf("garbage.png");
    WriteBytes(garbage, std::string("\x89PNG\r\n\x1a\n", 8) + std::string(100, 'x'));
    Expected<Image> read = ReadImage(garbage);
    ASSERT_FALSE(read.ok());
    EXPECT_NE(read.status().message().find(garbage), std::string::npos);

    const std::string whole = PathOf("whole.png");
    ASSERT_TRUE(WriteImage(whole, Ramp(64, 64), {}).ok());
    const std::string bytes = ReadBytes(whole);
    const std::string cut = PathOf("cut.png");
    WriteBytes(cut, bytes.substr(0, bytes.size() / 2));
    Expected<Image> truncated = ReadImage(cut);
    ASSERT_FALSE(truncated.ok());
    EXPECT_NE(truncated.status().message().find(cut), std::string::npos);

    const std::string exr = PathOf("text.exr");
    WriteBytes(exr, "this is not an image");
    Expected<Image> text = ReadImage(exr);
    ASSERT_FALSE(text.ok());
    EXPECT_NE(text.status().message().find(exr), std::string::npos);
}

TEST_F(ImageFileTest, DecodeFromMemoryMatchesReadingTheFile) {
    const Image image = Ramp(9, 5);
    for (const std::string& name :
         std::vector<std::string>{"mem.png", "mem.exr", "mem.tif", "mem.hdr", "mem.jpg"}) {
        const std::string path = PathOf(name);
        ASSERT_TRUE(WriteImage(path, image, {}).ok()) << name;
        Expected<Image> fromFile = ReadImage(path);
        ASSERT_TRUE(fromFile.ok()) << fromFile.status().message();
        Expected<Image> fromMemory = DecodeImage(ReadBytes(path), "textures/" + name);
        ASSERT_TRUE(fromMemory.ok()) << fromMemory.status().message();
        ASSERT_EQ(fromMemory->width, 9) << name;
        ASSERT_EQ(fromMemory->height, 5) << name;
        for (size_t i = 0; i < image.pixels.size(); ++i) {
            EXPECT_EQ(fromMemory->pixels[i], fromFile->pixels[i]) << name << " " << i;
        }
    }
}

TEST(DecodeImageTest, BadBytesFailNamingTheName) {
    for (const char* bytes : {"", "not an image at all"}) {
        Expected<Image> decoded = DecodeImage(bytes, "textures/wood.png");
        ASSERT_FALSE(decoded.ok());
        EXPECT_NE(decoded.status().message().find("textures/wood.png"), std::string::npos)
            << decoded.status().message();
    }
}

// Writes an 8-bit PNG with `channels` channels straight through OpenImageIO.
void WriteRawPng(const std::string& path, int channels, const std::vector<uint8_t>& codes) {
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out);
    OIIO::ImageSpec spec(int(codes.size()) / channels, 1, channels, OIIO::TypeDesc::UINT8);
    if (channels == 2) spec.alpha_channel = 1;
    // The codes as given: by default the writer would un-premultiply them by alpha.
    spec.attribute("oiio:UnassociatedAlpha", 1);
    ASSERT_TRUE(out->open(path, spec)) << out->geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, codes.data())) << out->geterror();
    ASSERT_TRUE(out->close());
}

TEST_F(ImageFileTest, GreyIsReplicatedAndAlphaDropped) {
    const float lin100 = SrgbToLinear(100.0f / 255.0f);
    const float lin200 = SrgbToLinear(200.0f / 255.0f);

    WriteRawPng(PathOf("grey.png"), 1, {100, 200});
    Expected<Image> grey = ReadImage(PathOf("grey.png"));
    ASSERT_TRUE(grey.ok()) << grey.status().message();
    EXPECT_EQ(grey->at(0, 0), Color(lin100));
    EXPECT_EQ(grey->at(1, 0), Color(lin200));

    WriteRawPng(PathOf("greyalpha.png"), 2, {100, 0, 200, 128});
    Expected<Image> greyAlpha = ReadImage(PathOf("greyalpha.png"));
    ASSERT_TRUE(greyAlpha.ok()) << greyAlpha.status().message();
    // The colour as stored, not premultiplied by alpha (which would make pixel 0 black).
    EXPECT_EQ(greyAlpha->at(0, 0), Color(lin100));
    EXPECT_EQ(greyAlpha->at(1, 0), Color(lin200));

    WriteRawPng(PathOf("rgba.png"), 4, {100, 200, 0, 0, 200, 100, 255, 255});
    Expected<Image> rgba = ReadImage(PathOf("rgba.png"));
    ASSERT_TRUE(rgba.ok()) << rgba.status().message();
    EXPECT_EQ(rgba->at(0, 0), Color(lin100, lin200, 0.0f));
    EXPECT_EQ(rgba->at(1, 0), Color(lin200, lin100, 1.0f));
}

}  // namespace
}  // namespace rayfarm::image
