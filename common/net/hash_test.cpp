#include "common/net/hash.h"

#include <gtest/gtest.h>

namespace rayfarm::net {
namespace {

// Published FNV-1a 64 test vectors (from the FNV reference test suite).
TEST(HashTest, Fnv1aKnownVectors) {
    Fnv1a64 empty;
    EXPECT_EQ(empty.digest(), 0xcbf29ce484222325ull);
    Fnv1a64 a;
    a.Update("a");
    EXPECT_EQ(a.digest(), 0xaf63dc4c8601ec8cull);
    Fnv1a64 foobar;
    foobar.Update("foobar");
    EXPECT_EQ(foobar.digest(), 0x85944171f73967e8ull);
}

TEST(HashTest, FieldsCannotBeConfused) {
    Fnv1a64 ab_c;
    ab_c.UpdateField("ab");
    ab_c.UpdateField("c");
    Fnv1a64 a_bc;
    a_bc.UpdateField("a");
    a_bc.UpdateField("bc");
    EXPECT_NE(ab_c.digest(), a_bc.digest());
}

}  // namespace
}  // namespace rayfarm::net
