#include "coordinator/file_budget.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstddef>

namespace rayfarm::coordinator {
namespace {

TEST(FileBudget, TheSharesNeverExceedTheLimitAndNoneIsEmpty) {
    for (size_t limit : {0, 1, 7, 8, 9, 31, 64, 100, 256, 1024, 4096, 20000, 1 << 20}) {
        for (size_t hardMaxWaiting : {1, 64, 256}) {
            const FileBudget b = FileBudgetFor(limit, hardMaxWaiting);
            EXPECT_GE(b.limit, limit);
            EXPECT_EQ(b.own + b.waiting + b.workers, b.limit) << limit;
            EXPECT_GE(b.own, 1u);
            EXPECT_GE(b.waiting, 1u);
            EXPECT_GE(b.workers, 1u);
            EXPECT_LE(b.waiting, hardMaxWaiting);
        }
    }
}

TEST(FileBudget, TheUsualLimitsGiveMostToWorkers) {
    // Debian's default soft limit for a login session, and a typical server's.
    const FileBudget small = FileBudgetFor(1024, 256);
    EXPECT_EQ(small.own, 128u);
    EXPECT_EQ(small.waiting, 256u);
    EXPECT_EQ(small.workers, 640u);
    const FileBudget large = FileBudgetFor(65536, 256);
    EXPECT_EQ(large.waiting, 256u);
    EXPECT_EQ(large.own, 8192u);
    EXPECT_EQ(large.workers, 65536u - 8192u - 256u);
}

TEST(FileBudget, RaisingGoesToTheHardLimitAndNeverLowers) {
    rlimit before{};
    ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &before), 0);
    const size_t raised = RaiseOpenFileLimit();
    rlimit after{};
    ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &after), 0);
    EXPECT_EQ(raised, size_t(after.rlim_cur));
    EXPECT_GE(after.rlim_cur, before.rlim_cur);
    if (before.rlim_max != RLIM_INFINITY) {
        EXPECT_EQ(after.rlim_cur, before.rlim_max);
    }
    EXPECT_EQ(RaiseOpenFileLimit(), raised);  // a second call changes nothing
}

}  // namespace
}  // namespace rayfarm::coordinator
