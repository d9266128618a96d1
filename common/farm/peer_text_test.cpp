#include "common/farm/peer_text.h"

#include <gtest/gtest.h>

namespace rayfarm::farm {
namespace {

TEST(PeerTextTest, PrintableTextIsKeptAsIs) {
    EXPECT_EQ(PeerText("cannot open missing-wood.png"), "cannot open missing-wood.png");
    EXPECT_EQ(PeerText(""), "");
}

TEST(PeerTextTest, ControlBytesAndBackslashesAreEscaped) {
    EXPECT_EQ(PeerText(std::string("a\nb\x1b[2J\0z", 9)), "a\\x0ab\\x1b[2J\\x00z");
    EXPECT_EQ(PeerText("\\x41"), "\\\\x41");  // a forged escape stays visibly forged
    EXPECT_EQ(PeerText("\xff"), "\\xff");
}

TEST(PeerTextTest, LongTextIsCutAndItsLengthNamed) {
    const std::string huge(120 * 1000 * 1000 / 1000, 'x');  // 120 kB stands for 120 MB
    const std::string logged = PeerText(huge);
    EXPECT_EQ(logged, std::string(kMaxPeerTextBytes, 'x') + "... (120000 bytes)");
    // An escape is never cut in half.
    EXPECT_EQ(PeerText("ab\n", 4), "ab... (3 bytes)");
}

}  // namespace
}  // namespace rayfarm::farm
