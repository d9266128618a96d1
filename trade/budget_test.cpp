#include "trade/budget.h"

#include <gtest/gtest.h>

namespace rayfarm::trade {
namespace {

TEST(SweepBudget, StopsBeforeTheNextSettingWouldOverrun) {
    EXPECT_TRUE(BudgetAllowsNext(5.0, 1.0, 3, 8.0, 4));   // 5 + 3 x 1 fits in 8
    EXPECT_FALSE(BudgetAllowsNext(5.5, 1.0, 3, 8.0, 4));  // 5.5 + 3 would not
}

TEST(SweepBudget, TheFirstSettingAlwaysRuns) {
    EXPECT_TRUE(BudgetAllowsNext(0.0, 0.0, 1, 0.0, 0));
    EXPECT_FALSE(BudgetAllowsNext(0.1, 0.1, 1, 0.0, 1));
}

}  // namespace
}  // namespace rayfarm::trade
