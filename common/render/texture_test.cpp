#include "common/render/texture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace rayfarm::render {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

// 4 x 2 texels whose values are multiples of 1/16, so averages of two or four are exact.
// Texel (i, j) is (i / 4, j / 2, (i + 4 j) / 16).
Texture Checker() {
    util::LargeVector<Color> texels;
    for (int j = 0; j < 2; ++j) {
        for (int i = 0; i < 4; ++i) {
            texels.emplace_back(float(i) / 4.0f, float(j) / 2.0f, float(i + 4 * j) / 16.0f);
        }
    }
    return Texture::FromTexels(4, 2, std::move(texels));
}

Color TexelOf(int i, int j) {
    return Color(float(i) / 4.0f, float(j) / 2.0f, float(i + 4 * j) / 16.0f);
}

Vec2 CentreOf(int i, int j) { return Vec2((float(i) + 0.5f) / 4.0f, (float(j) + 0.5f) / 2.0f); }

TEST(TextureTest, TexelCentresGiveTheTexel) {
    const Texture texture = Checker();
    EXPECT_EQ(texture.width(), 4);
    EXPECT_EQ(texture.height(), 2);
    for (TextureWrap wrap : {TextureWrap::kRepeat, TextureWrap::kClamp}) {
        for (int j = 0; j < 2; ++j) {
            for (int i = 0; i < 4; ++i) {
                EXPECT_EQ(texture.Lookup(CentreOf(i, j), wrap), TexelOf(i, j)) << i << "," << j;
            }
        }
    }
}

TEST(TextureTest, VZeroIsTheTopRow) {
    // Row 0 of the texel array is the top of the image, looked up near v = 0.
    const Texture texture = Checker();
    EXPECT_EQ(texture.Lookup(Vec2(0.375f, 0.0f), TextureWrap::kClamp), TexelOf(1, 0));
    EXPECT_EQ(texture.Lookup(Vec2(0.375f, 1.0f), TextureWrap::kClamp), TexelOf(1, 1));
}

TEST(TextureTest, HalfwayBetweenTexelsIsTheAverage) {
    const Texture texture = Checker();
    for (TextureWrap wrap : {TextureWrap::kRepeat, TextureWrap::kClamp}) {
        // Between texels 1 and 2 of row 0 (u = 0.5), between the rows (v = 0.5).
        EXPECT_EQ(texture.Lookup(Vec2(0.5f, 0.25f), wrap), (TexelOf(1, 0) + TexelOf(2, 0)) / 2.0f);
        EXPECT_EQ(texture.Lookup(Vec2(0.125f, 0.5f), wrap), (TexelOf(0, 0) + TexelOf(0, 1)) / 2.0f);
        const Color corner = (TexelOf(1, 0) + TexelOf(2, 0) + TexelOf(1, 1) + TexelOf(2, 1)) / 4.0f;
        EXPECT_EQ(texture.Lookup(Vec2(0.5f, 0.5f), wrap), corner);
    }
    // A quarter of the way from texel 0 to texel 1: weights 3/4 and 1/4.
    const Color quarter = texture.Lookup(Vec2(0.1875f, 0.25f), TextureWrap::kClamp);
    EXPECT_EQ(quarter, TexelOf(0, 0) * 0.75f + TexelOf(1, 0) * 0.25f);
}

TEST(TextureTest, RepeatWrapsAndClampHoldsTheEdge) {
    const Texture texture = Checker();
    const float row0 = 0.25f;
    // At u = 0 repeat blends the last and first texels, clamp holds the first.
    EXPECT_EQ(texture.Lookup(Vec2(0.0f, row0), TextureWrap::kRepeat),
              (TexelOf(3, 0) + TexelOf(0, 0)) / 2.0f);
    EXPECT_EQ(texture.Lookup(Vec2(0.0f, row0), TextureWrap::kClamp), TexelOf(0, 0));
    EXPECT_EQ(texture.Lookup(Vec2(1.0f, row0), TextureWrap::kRepeat),
              (TexelOf(3, 0) + TexelOf(0, 0)) / 2.0f);
    EXPECT_EQ(texture.Lookup(Vec2(1.0f, row0), TextureWrap::kClamp), TexelOf(3, 0));
    // Vertically likewise: v = 0 blends the bottom row in under repeat.
    EXPECT_EQ(texture.Lookup(Vec2(0.125f, 0.0f), TextureWrap::kRepeat),
              (TexelOf(0, 0) + TexelOf(0, 1)) / 2.0f);
    // Beyond the edge clamp keeps returning the edge texel.
    EXPECT_EQ(texture.Lookup(Vec2(7.5f, -3.0f), TextureWrap::kClamp), TexelOf(3, 0));
    EXPECT_EQ(texture.Lookup(Vec2(-0.01f, 1.5f), TextureWrap::kClamp), TexelOf(0, 1));
}

TEST(TextureTest, RepeatIsPeriodicIncludingNegativeCoordinates) {
    const Texture texture = Checker();
    for (int j = 0; j < 2; ++j) {
        for (int i = 0; i < 4; ++i) {
            const Vec2 centre = CentreOf(i, j);
            for (float shift : {-1.0f, -3.0f, 1.0f, 5.0f, -1000.0f}) {
                EXPECT_EQ(texture.Lookup(centre + Vec2(shift, -shift), TextureWrap::kRepeat),
                          TexelOf(i, j))
                    << i << "," << j << " shift " << shift;
            }
        }
    }
    // A tiny negative u is just left of u = 0, not an index of -1 or 4.
    const Color nearZero = texture.Lookup(Vec2(-1e-9f, 0.25f), TextureWrap::kRepeat);
    EXPECT_EQ(nearZero, texture.Lookup(Vec2(0.0f, 0.25f), TextureWrap::kRepeat));
}

void ExpectWithinTexelRange(const Color& c) {
    for (int k = 0; k < 3; ++k) {
        EXPECT_TRUE(std::isfinite(c[k]));
        EXPECT_GE(c[k], 0.0f);
        EXPECT_LE(c[k], 1.0f);
    }
}

TEST(TextureTest, HugeAndNonFiniteCoordinatesStayFiniteAndInRange) {
    const Texture texture = Checker();
    const float odd[] = {1e7f, -1e7f, 3e38f, -3e38f, 16777217.0f, -8388607.5f, kInf, -kInf, kNan};
    for (TextureWrap wrap : {TextureWrap::kRepeat, TextureWrap::kClamp}) {
        for (float u : odd) {
            for (float v : odd) ExpectWithinTexelRange(texture.Lookup(Vec2(u, v), wrap));
            ExpectWithinTexelRange(texture.Lookup(Vec2(u, 0.3f), wrap));
        }
    }
    // Integers (every float this large is one) wrap to 0; NaN is taken as 0.
    EXPECT_EQ(texture.Lookup(Vec2(1e7f, -1e7f), TextureWrap::kRepeat),
              texture.Lookup(Vec2(0.0f, 0.0f), TextureWrap::kRepeat));
    EXPECT_EQ(texture.Lookup(Vec2(kNan, kNan), TextureWrap::kRepeat),
              texture.Lookup(Vec2(0.0f, 0.0f), TextureWrap::kRepeat));
    EXPECT_EQ(texture.Lookup(Vec2(kNan, 0.75f), TextureWrap::kClamp), TexelOf(0, 1));
    EXPECT_EQ(texture.Lookup(Vec2(kInf, -kInf), TextureWrap::kClamp), TexelOf(3, 0));
}

TEST(TextureTest, OneTexelTextureReturnsItsTexelEverywhere) {
    const Color only(0.3f, 0.6f, 0.9f);
    const Texture texture = Texture::FromTexels(1, 1, {only});
    const float coordinates[] = {0.0f, 0.5f, 1.0f, 0.123f, -0.7f, 1e7f, -1e7f, kInf, kNan};
    for (TextureWrap wrap : {TextureWrap::kRepeat, TextureWrap::kClamp}) {
        for (float u : coordinates) {
            for (float v : coordinates) EXPECT_EQ(texture.Lookup(Vec2(u, v), wrap), only);
        }
    }
}

TEST(TextureTest, NonPowerOfTwoCentresAreCloseToTheTexel) {
    // (i + 0.5) / 3 is not exact in float, so centres land within rounding of the texel.
    util::LargeVector<Color> texels;
    for (int k = 0; k < 9; ++k) texels.emplace_back(float(k) / 8.0f, 1.0f - float(k) / 8.0f, 0.5f);
    const Texture texture = Texture::FromTexels(3, 3, texels);
    for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 3; ++i) {
            const Vec2 centre((float(i) + 0.5f) / 3.0f, (float(j) + 0.5f) / 3.0f);
            const Color c = texture.Lookup(centre, TextureWrap::kRepeat);
            for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], texels[size_t(j * 3 + i)][k], 1e-6f);
        }
    }
}

TEST(TextureTest, NonFiniteTexelsBecomeBlack) {
    const Texture texture =
        Texture::FromTexels(2, 1, {Color(kNan, 0.5f, kInf), Color(0.25f, -kInf, 1.0f)});
    EXPECT_EQ(texture.Lookup(Vec2(0.25f, 0.5f), TextureWrap::kClamp), Color(0.0f, 0.5f, 0.0f));
    EXPECT_EQ(texture.Lookup(Vec2(0.75f, 0.5f), TextureWrap::kClamp), Color(0.25f, 0.0f, 1.0f));
}

}  // namespace
}  // namespace rayfarm::render
