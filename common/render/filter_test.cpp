#include "common/render/filter.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/render/reconstruction.h"

namespace rayfarm::render {
namespace {

TEST(Filter, GaussianSupportReachesHalfAPixelIntoEachNeighbour) {
    Filter f(FilterKind::kGaussian, 4, 0.5f);
    EXPECT_EQ(f.extent(), 2);
    EXPECT_EQ(f.windowSide(), 8);  // 8x8 sub-pixels at 4x4
    Filter odd(FilterKind::kGaussian, 3, 0.5f);
    EXPECT_EQ(odd.windowSide(), 5);
    Filter box(FilterKind::kBox, 4, 0.5f);
    EXPECT_EQ(box.windowSide(), 4);
}

TEST(Filter, GaussianWeightsAreSymmetricAndPeakAtTheCentre) {
    Filter f(FilterKind::kGaussian, 4, 0.5f);
    for (int j = 0; j < 8; ++j) {
        for (int i = 0; i < 8; ++i) {
            EXPECT_FLOAT_EQ(f.Weight(i, j), f.Weight(7 - i, j));
            EXPECT_FLOAT_EQ(f.Weight(i, j), f.Weight(j, i));
            EXPECT_GT(f.Weight(i, j), 0.0f);
        }
    }
    EXPECT_GT(f.Weight(3, 3), f.Weight(0, 3));
    // Cell (3, 3) is 1/8 pixel from the centre on each axis, (0, 0) is 7/8.
    const double sigma = 0.5;
    EXPECT_NEAR(f.Weight(0, 0) / f.Weight(3, 3),
                std::exp(-(2 * 0.875 * 0.875 - 2 * 0.125 * 0.125) / (2 * sigma * sigma)), 1e-6);
}

// The shortcut for interior pixels returns, bit for bit, the sum it stands for.
TEST(Filter, InteriorPixelsGetTheirOwnWeightSum) {
    for (FilterKind kind : {FilterKind::kGaussian, FilterKind::kBox}) {
        for (int n = 1; n <= 6; ++n) {
            Filter f(kind, n, 0.4f);
            for (int y = 0; y < 5; ++y) {
                for (int x = 0; x < 7; ++x) {
                    const float clipped = ClippedWeightSum(f, x, y, 7, 5);
                    EXPECT_EQ(WeightSum(f, x, y, 7, 5), clipped) << n << " " << x << " " << y;
                    // At the image's edge a window with an extent loses cells, and weight.
                    if ((x > 0 && y > 0 && x < 6 && y < 4) || f.extent() == 0) {
                        EXPECT_EQ(clipped, f.InteriorWeightSum()) << n << " " << x << " " << y;
                    } else {
                        EXPECT_LT(clipped, f.InteriorWeightSum()) << n << " " << x << " " << y;
                    }
                }
            }
        }
    }
}

TEST(Filter, ReconstructionIsNormalisedEverywhereIncludingImageEdges) {
    for (FilterKind kind : {FilterKind::kGaussian, FilterKind::kBox}) {
        Filter f(kind, 4, 0.5f);
        const int w = 5, h = 3;
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                Color c = ReconstructPixel(f, x, y, w, h, [](int, int) { return Color(0.25f); });
                EXPECT_NEAR(c.x, 0.25f, 1e-6f) << x << "," << y;
            }
        }
    }
}

TEST(Filter, BoxAveragesOnlyThePixelsOwnSamples) {
    Filter f(FilterKind::kBox, 2, 0.5f);
    // Sub-pixel cells of pixel (1, 0) hold 1, every other cell 0.
    Color c = ReconstructPixel(f, 1, 0, 3, 1,
                               [](int sx, int) { return Color(sx / 2 == 1 ? 1.0f : 0.0f); });
    EXPECT_FLOAT_EQ(c.x, 1.0f);
}

TEST(Filter, EdgePixelsUseOnlySamplesThatExist) {
    Filter f(FilterKind::kGaussian, 4, 0.5f);
    int outside = 0;
    ReconstructPixel(f, 0, 0, 2, 2, [&](int sx, int sy) {
        if (sx < 0 || sy < 0 || sx >= 8 || sy >= 8) ++outside;
        return Color(1.0f);
    });
    EXPECT_EQ(outside, 0);
}

}  // namespace
}  // namespace rayfarm::render
