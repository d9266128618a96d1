#include "common/util/line_budget.h"

#include <gtest/gtest.h>

namespace rayfarm::util {
namespace {

using std::chrono::milliseconds;

TEST(LineBudgetTest, LetsThroughSoManyASecondAndCountsTheRest) {
    LineBudget budget(3);
    const LineBudget::Clock::time_point t0{std::chrono::hours(1)};
    uint64_t heldBack = 99;
    for (int i = 0; i < 3; ++i) {
        ASSERT_TRUE(budget.Allow(t0 + milliseconds(i), &heldBack));
        EXPECT_EQ(heldBack, 0u);
    }
    for (int i = 0; i < 1000; ++i) EXPECT_FALSE(budget.Allow(t0 + milliseconds(10), &heldBack));
    EXPECT_EQ(budget.totalHeldBack(), 1000u);
    // The next second's first line names what was held back.
    ASSERT_TRUE(budget.Allow(t0 + milliseconds(1001), &heldBack));
    EXPECT_EQ(heldBack, 1000u);
    ASSERT_TRUE(budget.Allow(t0 + milliseconds(1002), &heldBack));
    EXPECT_EQ(heldBack, 0u);
}

}  // namespace
}  // namespace rayfarm::util
