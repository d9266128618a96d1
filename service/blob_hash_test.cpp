#include "service/blob_hash.h"

#include <gtest/gtest.h>

#include <string>

namespace rayfarm::service {
namespace {

// FIPS 180-2's test vectors.
TEST(BlobHash, IsSha256InLowerCaseHex) {
    EXPECT_EQ(BlobHash(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(BlobHash("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(BlobHash(std::string(1000000, 'a')),
              "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(BlobHash, ZeroBytesCount) {
    EXPECT_NE(BlobHash(std::string("a\0b", 3)), BlobHash(std::string("a\0c", 3)));
}

TEST(BlobHash, ShapeCheck) {
    EXPECT_TRUE(IsBlobHash(BlobHash("x")));
    EXPECT_FALSE(IsBlobHash(""));
    EXPECT_FALSE(IsBlobHash(std::string(64, 'A')));  // upper case is not our spelling
    EXPECT_FALSE(IsBlobHash(std::string(63, 'a')));
    EXPECT_FALSE(IsBlobHash(std::string(64, 'g')));
    EXPECT_FALSE(IsBlobHash("' OR 1=1 --"));
}

}  // namespace
}  // namespace rayfarm::service
