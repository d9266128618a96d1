#include "worker/bundle_fetches.h"

#include <gtest/gtest.h>

namespace rayfarm::worker {
namespace {

proto::TileJob JobFor(const std::string& hash, int tile) {
    proto::TileJob job;
    job.mutable_key()->set_render_id(42);
    job.mutable_key()->set_tile_index(tile);
    job.mutable_key()->set_attempt(0);
    job.set_bundle_hash(hash);
    return job;
}

TEST(BundleFetchesTest, AsksOncePerBundle) {
    BundleFetches fetches;
    EXPECT_TRUE(fetches.Park(JobFor("a", 0)));
    EXPECT_FALSE(fetches.Park(JobFor("a", 1)));
    EXPECT_TRUE(fetches.Park(JobFor("b", 2)));
}

TEST(BundleFetchesTest, AnArrivedBundleReleasesItsJobsInArrivalOrder) {
    BundleFetches fetches;
    (void)fetches.Park(JobFor("a", 3));
    (void)fetches.Park(JobFor("b", 9));
    (void)fetches.Park(JobFor("a", 1));
    std::optional<std::vector<proto::TileJob>> jobs = fetches.TakeArrived("a");
    ASSERT_TRUE(jobs.has_value());
    ASSERT_EQ(jobs->size(), 2u);
    EXPECT_EQ((*jobs)[0].key().tile_index(), 3);
    EXPECT_EQ((*jobs)[1].key().tile_index(), 1);
    // Taken: a second copy of the bundle was not asked for.
    EXPECT_FALSE(fetches.TakeArrived("a").has_value());
    EXPECT_TRUE(fetches.TakeArrived("b").has_value());
}

TEST(BundleFetchesTest, ABundleNobodyAskedForReleasesNothing) {
    BundleFetches fetches;
    EXPECT_FALSE(fetches.TakeArrived("a").has_value());
}

TEST(BundleFetchesTest, ACancelledJobIsNotReleased) {
    BundleFetches fetches;
    (void)fetches.Park(JobFor("a", 0));
    (void)fetches.Park(JobFor("a", 1));
    EXPECT_TRUE(fetches.Cancel(farm::FromProto(JobFor("a", 0).key())));
    EXPECT_FALSE(fetches.Cancel(farm::FromProto(JobFor("a", 0).key())));
    EXPECT_FALSE(fetches.Cancel(farm::FromProto(JobFor("a", 7).key())));
    std::optional<std::vector<proto::TileJob>> jobs = fetches.TakeArrived("a");
    ASSERT_TRUE(jobs.has_value());
    ASSERT_EQ(jobs->size(), 1u);
    EXPECT_EQ((*jobs)[0].key().tile_index(), 1);
}

TEST(BundleFetchesTest, CancellingEveryJobKeepsTheRequestButAsksAgainForTheNext) {
    BundleFetches fetches;
    (void)fetches.Park(JobFor("a", 0));
    EXPECT_TRUE(fetches.Cancel(farm::FromProto(JobFor("a", 0).key())));
    // The next job finds nobody waiting and asks again; the bundle is welcome either way.
    EXPECT_TRUE(fetches.Park(JobFor("a", 1)));
    std::optional<std::vector<proto::TileJob>> jobs = fetches.TakeArrived("a");
    ASSERT_TRUE(jobs.has_value());
    EXPECT_EQ(jobs->size(), 1u);
}

TEST(BundleFetchesTest, ClearForgetsEveryRequest) {
    BundleFetches fetches;
    (void)fetches.Park(JobFor("a", 0));
    fetches.Clear();
    EXPECT_FALSE(fetches.TakeArrived("a").has_value());
    EXPECT_TRUE(fetches.Park(JobFor("a", 0)));
}

}  // namespace
}  // namespace rayfarm::worker
