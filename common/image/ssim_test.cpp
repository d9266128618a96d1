#include "common/image/ssim.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/image/srgb.h"
#include "common/util/rng.h"

namespace rayfarm::image {
namespace {

Image Constant(int w, int h, float linear) {
    Image image{w, h, {}};
    image.pixels.assign(size_t(w) * h, Color(linear));
    return image;
}

// A smooth gradient with detail, so that every window has structure.
Image Pattern(int w, int h) {
    Image image = Constant(w, h, 0);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const float v = 0.5f + 0.4f * std::sin(0.7f * float(x)) * std::cos(0.45f * float(y));
            image.at(x, y) = Color(v, 0.8f * v, 1.0f - v);
        }
    }
    return image;
}

Image WithNoise(Image image, float amplitude, uint64_t seed) {
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        const util::Uniform2 u = util::ToUniform2(util::HashCombine(seed, i));
        image.pixels[i] += Color(amplitude * (u.u - 0.5f));
    }
    return image;
}

TEST(SsimTest, IdenticalImagesScoreOne) {
    const Image a = Pattern(40, 30);
    Expected<double> s = Ssim(a, a);
    ASSERT_TRUE(s.ok());
    EXPECT_NEAR(*s, 1.0, 1e-12);
}

TEST(SsimTest, ConstantImagesFollowTheLuminanceTerm) {
    // No variance anywhere: SSIM reduces to (2 mx my + C1) / (mx^2 + my^2 + C1) on the
    // display values; linear 1 is display 1, linear 0.2 is display LinearToSrgb(0.2).
    const double mx = 1.0, my = LinearToSrgb(0.2f), c1 = 1e-4;
    const double expected = (2 * mx * my + c1) / (mx * mx + my * my + c1);
    Expected<double> s = Ssim(Constant(16, 12, 1.0f), Constant(16, 12, 0.2f));
    ASSERT_TRUE(s.ok());
    EXPECT_NEAR(*s, expected, 1e-9);
}

TEST(SsimTest, IsSymmetricAndFallsWithNoise) {
    const Image a = Pattern(48, 32);
    const Image slight = WithNoise(a, 0.02f, 1);
    const Image strong = WithNoise(a, 0.2f, 1);
    const double sSlight = *Ssim(a, slight);
    const double sStrong = *Ssim(a, strong);
    EXPECT_NEAR(sSlight, *Ssim(slight, a), 1e-12);
    EXPECT_LT(sSlight, 1.0);
    EXPECT_GT(sSlight, 0.9);
    EXPECT_GT(sSlight, 0.99);
    EXPECT_LT(sStrong, 0.95);
}

TEST(SsimTest, ValuesAboveOneAreClampedLikeADisplay) {
    // 1 and 5 both show as white.
    Expected<double> s = Ssim(Constant(8, 8, 1.0f), Constant(8, 8, 5.0f));
    ASSERT_TRUE(s.ok());
    EXPECT_NEAR(*s, 1.0, 1e-12);
}

TEST(SsimTest, TinyImagesAreMeasuredWithCutWindows) {
    Expected<double> s = Ssim(Constant(1, 1, 0.5f), Constant(1, 1, 0.5f));
    ASSERT_TRUE(s.ok());
    EXPECT_NEAR(*s, 1.0, 1e-12);
    Image nan = Constant(3, 2, 0.5f);
    nan.pixels[0] = Color(std::nanf(""));
    Expected<double> withNan = Ssim(nan, Constant(3, 2, 0.5f));
    ASSERT_TRUE(withNan.ok());
    EXPECT_TRUE(std::isfinite(*withNan));
    EXPECT_LT(*withNan, 1.0);
}

TEST(SsimTest, SizeMismatchIsAnError) {
    Expected<double> s = Ssim(Constant(4, 4, 0), Constant(4, 5, 0));
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.status().message().find("4x4 vs 4x5"), std::string::npos);
}

}  // namespace
}  // namespace rayfarm::image
