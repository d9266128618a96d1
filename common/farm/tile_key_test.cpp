#include "common/farm/tile_key.h"

#include <gtest/gtest.h>

namespace rayfarm::farm {
namespace {

TEST(TileKeyTest, RoundTripsThroughTheWire) {
    const TileKey key{0xfedcba9876543210ull, 41, 3};
    proto::TileKey wire;
    ToProto(key, &wire);
    proto::TileKey parsed;
    ASSERT_TRUE(parsed.ParseFromString(wire.SerializeAsString()));
    EXPECT_EQ(FromProto(parsed), key);
}

TEST(TileKeyTest, EveryPartTellsCopiesApart) {
    const TileKey key{7, 4, 1};
    EXPECT_NE(key, (TileKey{8, 4, 1}));
    EXPECT_NE(key, (TileKey{7, 5, 1}));
    EXPECT_NE(key, (TileKey{7, 4, 2}));
    EXPECT_LT(key, (TileKey{7, 4, 2}));
}

TEST(TileKeyTest, DescribeNamesRenderTileAndAttempt) {
    EXPECT_EQ(Describe(TileKey{0x123456789abcdef0ull, 7, 2}), "render 9abcdef0 tile 7 attempt 2");
}

TEST(TileKeyTest, TileFailedCarriesKeyMessageAndKind) {
    const TileKey key{9, 2, 5};
    proto::Envelope bundle = TileFailedMessage(key, "missing texture", TileFailure::kBundle);
    ASSERT_TRUE(bundle.has_tile_failed());
    EXPECT_EQ(FromProto(bundle.tile_failed().key()), key);
    EXPECT_EQ(bundle.tile_failed().message(), "missing texture");
    EXPECT_TRUE(bundle.tile_failed().bundle_error());
    EXPECT_FALSE(bundle.tile_failed().cancelled());

    proto::Envelope cancelled = TileFailedMessage(key, "cancelled", TileFailure::kCancelled);
    EXPECT_FALSE(cancelled.tile_failed().bundle_error());
    EXPECT_TRUE(cancelled.tile_failed().cancelled());
    proto::Envelope plain = TileFailedMessage(key, "oops", TileFailure::kTile);
    EXPECT_FALSE(plain.tile_failed().bundle_error());
    EXPECT_FALSE(plain.tile_failed().cancelled());
}

}  // namespace
}  // namespace rayfarm::farm
