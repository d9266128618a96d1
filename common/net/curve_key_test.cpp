#include "common/net/curve_key.h"

#include <gtest/gtest.h>

#include <string>

namespace rayfarm::net {
namespace {

TEST(CurveKeyTest, GeneratedPairIsValidAndItsPublicHalfDerivesFromTheSecret) {
    Expected<CurveKeyPair> pair = GenerateCurveKeyPair();
    ASSERT_TRUE(pair.ok()) << pair.status().message();
    EXPECT_EQ(pair->publicKey.z85().size(), CurveKey::kZ85Length);
    EXPECT_NE(pair->publicKey, pair->secretKey);
    Expected<CurveKey> derived = PublicKeyOf(pair->secretKey);
    ASSERT_TRUE(derived.ok());
    EXPECT_EQ(*derived, pair->publicKey);
    Expected<CurveKeyPair> other = GenerateCurveKeyPair();
    ASSERT_TRUE(other.ok());
    EXPECT_NE(other->secretKey, pair->secretKey);
}

TEST(CurveKeyTest, Z85TextRoundTripsThroughBinary) {
    Expected<CurveKeyPair> pair = GenerateCurveKeyPair();
    ASSERT_TRUE(pair.ok());
    Expected<CurveKey> parsed = CurveKey::FromZ85(pair->publicKey.z85());
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, pair->publicKey);
    std::array<uint8_t, CurveKey::kBinaryLength> zeros{};
    EXPECT_EQ(CurveKey::FromBinary(zeros).z85(), std::string(40, '0'));
}

TEST(CurveKeyTest, RefusesWrongLengthForeignCharactersAndOverflowingGroups) {
    Expected<CurveKey> shortKey = CurveKey::FromZ85(std::string(39, 'a'));
    ASSERT_FALSE(shortKey.ok());
    EXPECT_NE(shortKey.status().message().find("has 39"), std::string::npos);

    std::string withSpace(40, 'a');
    withSpace[7] = ' ';
    Expected<CurveKey> spaced = CurveKey::FromZ85(withSpace);
    ASSERT_FALSE(spaced.ok());
    EXPECT_NE(spaced.status().message().find("character 8"), std::string::npos);
    // The message never repeats the text, which may be somebody's secret.
    EXPECT_EQ(spaced.status().message().find("aaaa"), std::string::npos);

    // "#####" is 85^5 - 1, more than four bytes hold.
    Expected<CurveKey> overflow = CurveKey::FromZ85(std::string(40, '#'));
    EXPECT_FALSE(overflow.ok());
}

TEST(CurveKeyTest, AbbreviationShowsOnlyTheStart) {
    Expected<CurveKeyPair> pair = GenerateCurveKeyPair();
    ASSERT_TRUE(pair.ok());
    const std::string shown = pair->secretKey.Abbreviated();
    EXPECT_LT(shown.size(), 16u);
    EXPECT_EQ(shown.substr(0, 8), pair->secretKey.z85().substr(0, 8));
}

}  // namespace
}  // namespace rayfarm::net
