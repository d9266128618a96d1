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

TEST(SweepBudget, ShortSettingsCountTheirExtraRepeats) {
    // 10 ms renders repeat until 0.25 s: the next one is planned at 0.26 s, not 10 ms.
    EXPECT_TRUE(BudgetAllowsNext(0.7, 0.01, 1, 0.96, 4));
    EXPECT_FALSE(BudgetAllowsNext(0.75, 0.01, 1, 0.96, 4));
}

TEST(Repetitions, ShortRendersRepeatUntilTheClockCanRankThem) {
    EXPECT_TRUE(WantsAnotherRepetition(0, 0.0, 1));     // always one
    EXPECT_FALSE(WantsAnotherRepetition(1, 2.0, 1));    // one long render is enough
    EXPECT_TRUE(WantsAnotherRepetition(1, 2.0, 3));     // but --repeats is a floor
    EXPECT_TRUE(WantsAnotherRepetition(10, 0.1, 1));    // 10 ms each: keep going
    EXPECT_FALSE(WantsAnotherRepetition(26, 0.24, 1));  // up to 25 at the most
    EXPECT_FALSE(WantsAnotherRepetition(25, 0.1, 1));
    EXPECT_FALSE(WantsAnotherRepetition(12, 0.25, 1));  // 0.25 s of renders reached
}

}  // namespace
}  // namespace rayfarm::trade
