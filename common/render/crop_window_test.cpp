#include "common/render/crop_window.h"

#include <gtest/gtest.h>

namespace rayfarm::render {
namespace {

TEST(CropWindow, EndsAreExclusiveSoTheWholeFrameIsZeroZeroWidthHeight) {
    const CropWindow whole{0, 0, 640, 480};
    EXPECT_EQ(whole.width(), 640);
    EXPECT_EQ(whole.height(), 480);
    EXPECT_TRUE(CheckCropWindow(whole, 640, 480).ok());
    EXPECT_TRUE(CheckCropWindow({639, 479, 640, 480}, 640, 480).ok());  // the last pixel
    EXPECT_EQ(whole.ToText(), "0,0,640,480");
}

TEST(CropWindow, RefusesEmptyNegativeAndOutsideWindowsSayingWhy) {
    const Status empty = CheckCropWindow({5, 5, 5, 9}, 16, 16);
    EXPECT_NE(empty.message().find("is empty"), std::string::npos) << empty.message();
    EXPECT_FALSE(CheckCropWindow({5, 9, 8, 2}, 16, 16).ok());  // Y1 before Y0
    const Status negative = CheckCropWindow({-1, 0, 4, 4}, 16, 16);
    EXPECT_NE(negative.message().find("0 or more"), std::string::npos) << negative.message();
    const Status outside = CheckCropWindow({0, 0, 17, 4}, 16, 12);
    EXPECT_NE(outside.message().find("at most 16 and 12"), std::string::npos) << outside.message();
    EXPECT_NE(outside.message().find("16x12"), std::string::npos) << outside.message();
    EXPECT_FALSE(CheckCropWindow({0, 12, 4, 13}, 16, 12).ok());
}

}  // namespace
}  // namespace rayfarm::render
