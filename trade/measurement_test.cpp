#include "trade/measurement.h"

#include <gtest/gtest.h>

namespace rayfarm::trade {
namespace {

TEST(TradeMeasurement, MedianOfRenderTimes) {
    EXPECT_EQ(Median({}), 0.0);
    EXPECT_EQ(Median({0.3}), 0.3);
    EXPECT_EQ(Median({0.9, 0.1, 0.2}), 0.2);        // one slow render does not move it
    EXPECT_EQ(Median({0.4, 0.1, 0.2, 0.3}), 0.25);  // even: the middle two's mean
}

}  // namespace
}  // namespace rayfarm::trade
