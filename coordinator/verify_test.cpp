#include "coordinator/verify.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

namespace rayfarm::coordinator {
namespace {

int Count(const std::vector<bool>& chosen) {
    return int(std::count(chosen.begin(), chosen.end(), true));
}

TEST(TilesToVerifyTest, AFractionOfTheTilesExactlyRoundedUp) {
    EXPECT_EQ(Count(TilesToVerify(1, 64, 0)), 0);
    EXPECT_EQ(Count(TilesToVerify(1, 64, 0.25)), 16);
    EXPECT_EQ(Count(TilesToVerify(1, 63, 0.25)), 16);  // 15.75: at least the fraction
    EXPECT_EQ(Count(TilesToVerify(1, 64, 1)), 64);
    EXPECT_EQ(Count(TilesToVerify(1, 10, 0.01)), 1);  // any fraction above 0 checks something
    EXPECT_EQ(TilesToVerify(1, 0, 0.5).size(), 0u);
}

TEST(TilesToVerifyTest, TheSeedAloneChoosesTheTiles) {
    EXPECT_EQ(TilesToVerify(42, 200, 0.3), TilesToVerify(42, 200, 0.3));
    EXPECT_NE(TilesToVerify(42, 200, 0.3), TilesToVerify(43, 200, 0.3));
    // Not simply the first tiles, whose workers would know they are watched.
    const std::vector<bool> chosen = TilesToVerify(42, 200, 0.25);
    EXPECT_LT(Count(std::vector<bool>(chosen.begin(), chosen.begin() + 50)), 50);
    // A larger fraction checks what a smaller one does, and more.
    const std::vector<bool> more = TilesToVerify(42, 200, 0.5);
    for (size_t i = 0; i < chosen.size(); ++i) {
        if (chosen[i]) {
            EXPECT_TRUE(more[i]) << "tile " << i;
        }
    }
}

render::TileResult Result() {
    render::TileResult r;
    r.tileIndex = 3;
    r.rect = {4, 0, 8, 4};
    r.interiorPixels = {Color(0.5f), Color(0.25f, 0.125f, 1.0f)};
    r.borderPartials = {Color(0.75f)};
    r.rays.camera = 64;
    r.rays.shadow = 12;
    r.seconds = 0.5;
    return r;
}

TEST(SameTileBytesTest, EveryPixelBitAndRayCountCountsButNotTheSeconds) {
    const render::TileResult a = Result();
    render::TileResult b = a;
    b.seconds = 9;
    EXPECT_TRUE(SameTileBytes(a, b));
    b = a;
    b.interiorPixels[1].z = std::nextafter(1.0f, 2.0f);  // one bit
    EXPECT_FALSE(SameTileBytes(a, b));
    b = a;
    b.borderPartials[0] = Color(-0.0f);
    render::TileResult c = a;
    c.borderPartials[0] = Color(0.0f);
    EXPECT_FALSE(SameTileBytes(b, c));  // equal as numbers, not as bytes
    b = a;
    b.rays.shadow += 1;
    EXPECT_FALSE(SameTileBytes(a, b));
    b = a;
    b.interiorPixels.pop_back();
    EXPECT_FALSE(SameTileBytes(a, b));
    b = a;
    b.tileIndex = 4;
    EXPECT_FALSE(SameTileBytes(a, b));
    b = a;
    b.interiorPixels[0].x = std::numeric_limits<float>::quiet_NaN();
    EXPECT_TRUE(SameTileBytes(b, b));
}

}  // namespace
}  // namespace rayfarm::coordinator
