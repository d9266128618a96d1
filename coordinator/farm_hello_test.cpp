#include "coordinator/farm_hello.h"

#include <gtest/gtest.h>

#include "common/farm/protocol.h"

namespace rayfarm::coordinator {
namespace {

proto::Hello SameAsUs() {
    proto::Hello hello;
    hello.set_protocol_version(farm::kProtocolVersion);
    hello.set_build_id(farm::BuildId());
    hello.set_math_variant(farm::MathVariant());
    hello.set_host("lab7");
    hello.set_pid(42);
    return hello;
}

TEST(FarmHelloTest, AWorkerLikeUsJoinsWithoutWarnings) {
    EXPECT_EQ(RefusalOf(SameAsUs()), "");
    EXPECT_TRUE(DifferencesOf("w1", SameAsUs()).empty());
}

TEST(FarmHelloTest, AnotherProtocolVersionIsRefusedNamingBoth) {
    proto::Hello hello = SameAsUs();
    hello.set_protocol_version(farm::kProtocolVersion + 1);
    const std::string reason = RefusalOf(hello);
    EXPECT_NE(reason.find("lab7 pid 42"), std::string::npos) << reason;
    EXPECT_NE(reason.find("version " + std::to_string(farm::kProtocolVersion + 1)),
              std::string::npos)
        << reason;
    EXPECT_NE(reason.find("speaks version " + std::to_string(farm::kProtocolVersion)),
              std::string::npos)
        << reason;
}

TEST(FarmHelloTest, AnotherBuildOrMathVariantIsWarnedAbout) {
    proto::Hello hello = SameAsUs();
    hello.set_build_id("other-build");
    hello.set_math_variant(farm::MathVariant() == "fma" ? "sse2" : "fma");
    const std::vector<std::string> warnings = DifferencesOf("w3", hello);
    ASSERT_EQ(warnings.size(), 2u);
    EXPECT_NE(warnings[0].find("worker w3 on lab7 pid 42 runs build other-build"),
              std::string::npos)
        << warnings[0];
    EXPECT_NE(warnings[1].find("math code"), std::string::npos) << warnings[1];
    hello.set_math_variant("");  // an older worker does not say
    EXPECT_EQ(DifferencesOf("w3", hello).size(), 1u);
}

}  // namespace
}  // namespace rayfarm::coordinator
