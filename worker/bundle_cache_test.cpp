#include "worker/bundle_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "worker/test_scenes.h"

namespace rayfarm::worker {
namespace {

std::shared_ptr<CachedBundle> Named(const std::string& hash) {
    return std::make_shared<CachedBundle>(hash, testing::SphereBundle());
}

TEST(BundleCacheTest, FindsWhatWasInserted) {
    BundleCache cache(4);
    EXPECT_EQ(cache.Find("a"), nullptr);
    auto a = Named("a");
    cache.Insert(a);
    EXPECT_EQ(cache.Find("a"), a);
    EXPECT_EQ(cache.Find("b"), nullptr);
}

TEST(BundleCacheTest, EvictsTheLeastRecentlyUsedBeyondItsCapacity) {
    BundleCache cache(2);
    cache.Insert(Named("a"));
    cache.Insert(Named("b"));
    cache.Insert(Named("c"));
    EXPECT_EQ(cache.size(), 2u);
    EXPECT_EQ(cache.Find("a"), nullptr);
    EXPECT_NE(cache.Find("b"), nullptr);
    EXPECT_NE(cache.Find("c"), nullptr);
}

TEST(BundleCacheTest, FindingABundleMakesItTheMostRecentlyUsed) {
    BundleCache cache(2);
    cache.Insert(Named("a"));
    cache.Insert(Named("b"));
    ASSERT_NE(cache.Find("a"), nullptr);  // now b is the oldest
    cache.Insert(Named("c"));
    EXPECT_NE(cache.Find("a"), nullptr);
    EXPECT_EQ(cache.Find("b"), nullptr);
    EXPECT_NE(cache.Find("c"), nullptr);
}

TEST(BundleCacheTest, KeepsAtLeastOneBundle) {
    BundleCache cache(0);
    EXPECT_EQ(cache.capacity(), 1u);
    cache.Insert(Named("a"));
    EXPECT_NE(cache.Find("a"), nullptr);
    cache.Insert(Named("b"));
    EXPECT_EQ(cache.size(), 1u);
    EXPECT_NE(cache.Find("b"), nullptr);
}

TEST(BundleCacheTest, AnEvictedBundleLivesOnForTheJobsThatHoldIt) {
    BundleCache cache(1);
    std::shared_ptr<CachedBundle> held = Named("a");
    cache.Insert(held);
    cache.Insert(Named("b"));
    EXPECT_EQ(cache.Find("a"), nullptr);
    EXPECT_EQ(held->hash(), "a");
    EXPECT_EQ(held->bundle().mainFile, "sphere.sdl");
}

TEST(CachedBundleTest, BuildsItsWorldOnce) {
    CachedBundle cached("a", testing::SphereBundle());
    std::optional<double> first = cached.BuildWorldOnce();
    ASSERT_TRUE(first.has_value());
    EXPECT_GE(*first, 0.0);
    ASSERT_NE(cached.world(), nullptr) << cached.error();
    const render::World* world = cached.world();
    EXPECT_FALSE(cached.BuildWorldOnce().has_value());
    EXPECT_EQ(cached.world(), world);
    EXPECT_TRUE(cached.error().empty());
}

TEST(CachedBundleTest, ABrokenSceneKeepsItsError) {
    CachedBundle cached("broken", testing::MissingTextureBundle());
    EXPECT_TRUE(cached.BuildWorldOnce().has_value());
    EXPECT_EQ(cached.world(), nullptr);
    EXPECT_NE(cached.error().find("missing-wood.png"), std::string::npos) << cached.error();
    // Not retried: every later job gets the same answer at once.
    EXPECT_FALSE(cached.BuildWorldOnce().has_value());
    EXPECT_NE(cached.error().find("missing-wood.png"), std::string::npos);
}

TEST(CachedBundleTest, ThreadsRacingForTheWorldBuildItOnce) {
    CachedBundle cached("a", testing::SphereBundle());
    std::atomic<int> builders{0};
    std::vector<std::thread> threads;
    for (int i = 0; i < 4; ++i) {
        threads.emplace_back([&] {
            if (cached.BuildWorldOnce()) ++builders;
            EXPECT_NE(cached.world(), nullptr);
        });
    }
    for (std::thread& t : threads) t.join();
    EXPECT_EQ(builders.load(), 1);
}

}  // namespace
}  // namespace rayfarm::worker
