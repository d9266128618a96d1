#include "common/image/oiio/description_metadata.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace rayfarm::image {
namespace {

using Entries = std::vector<std::pair<std::string, std::string>>;

TEST(DescriptionMetadata, ValuesWithLineBreaksAndBackslashesRoundTrip) {
    const Entries entries = {{"rayfarm:scene", "C:\\scenes\\a b.sdl"},
                             {"rayfarm:settings", "spp=4\ndepth=5\r\nend\\n"},
                             {"rayfarm:empty", ""}};
    const std::string packed = PackDescription(entries);
    EXPECT_EQ(packed.find('\r'), std::string::npos);
    EXPECT_EQ(std::count(packed.begin(), packed.end(), '\n'), 2) << packed;
    const std::map<std::string, std::string> unpacked = UnpackDescription(packed);
    ASSERT_EQ(unpacked.size(), entries.size()) << packed;
    for (const auto& [key, value] : entries) EXPECT_EQ(unpacked.at(key), value) << key;
}

TEST(DescriptionMetadata, AValueMayHoldAnEqualsSign) {
    const std::map<std::string, std::string> unpacked =
        UnpackDescription(PackDescription({{"rayfarm:settings", "spp=4 seed=7"}}));
    EXPECT_EQ(unpacked.at("rayfarm:settings"), "spp=4 seed=7");
}

TEST(DescriptionMetadata, AnotherProgramsDescriptionIsNotReadAsOurs) {
    for (const std::string& foreign :
         {std::string(""), std::string("A sunset over the bay"),
          std::string("rayfarm:scene=a.sdl\nphotographer=someone"),  // one line not ours
          std::string("rayfarm:scene"),                              // no value
          std::string("rayfarm:scene=a\\qb"),                        // unknown escape
          std::string("rayfarm:scene=trailing\\"), std::string("rayfarm:scene=a.sdl\n")}) {
        EXPECT_TRUE(UnpackDescription(foreign).empty()) << foreign;
    }
}

TEST(DescriptionMetadata, OnlyOurKeysArePacked) {
    EXPECT_TRUE(IsRayfarmKey("rayfarm:scene"));
    EXPECT_FALSE(IsRayfarmKey("Software"));
    EXPECT_FALSE(IsRayfarmKey("Exif:ImageHistory"));
    EXPECT_FALSE(IsRayfarmKey("xrayfarm:scene"));
}

}  // namespace
}  // namespace rayfarm::image
