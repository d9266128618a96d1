#include "coordinator/parsed_bundles.h"

#include <gtest/gtest.h>

namespace rayfarm::coordinator {
namespace {

service::BundleManifest Manifest() {
    service::BundleManifest m;
    m.mainFile = "scene.sdl";
    m.format = "sdl";
    m.files = {{"scene.sdl", std::string(64, 'a')}, {"bunny.obj", std::string(64, 'b')}};
    return m;
}

TEST(ParsedBundlesTest, TheKeyIsEveryFileByNameAndHashTheMainFileAndTheFormat) {
    const std::string key = ParsedBundles::KeyOf(Manifest());
    service::BundleManifest reordered = Manifest();
    std::swap(reordered.files[0], reordered.files[1]);
    EXPECT_EQ(ParsedBundles::KeyOf(reordered), key);  // the same files in another order

    service::BundleManifest other = Manifest();
    other.files[1].hash = std::string(64, 'c');  // other bytes of the mesh
    EXPECT_NE(ParsedBundles::KeyOf(other), key);
    other = Manifest();
    other.files[1].name = "bunny2.obj";  // the same bytes under another name
    EXPECT_NE(ParsedBundles::KeyOf(other), key);
    other = Manifest();
    other.mainFile = "bunny.obj";
    EXPECT_NE(ParsedBundles::KeyOf(other), key);
    other = Manifest();
    other.format = "nff";
    EXPECT_NE(ParsedBundles::KeyOf(other), key);
    other = Manifest();
    other.files.pop_back();
    EXPECT_NE(ParsedBundles::KeyOf(other), key);
    // Names cannot run into each other: "ab" + "c" is not "a" + "bc".
    service::BundleManifest split1, split2;
    split1.files = {{"ab", "c"}};
    split2.files = {{"a", "bc"}};
    EXPECT_NE(ParsedBundles::KeyOf(split1), ParsedBundles::KeyOf(split2));
}

TEST(ParsedBundlesTest, RemembersUpToItsBoundAndForgetsTheOldestFirst) {
    ParsedBundles parsed;
    EXPECT_FALSE(parsed.LightsOf("k0").has_value());
    for (size_t i = 0; i < ParsedBundles::kKept; ++i) parsed.Remember("k" + std::to_string(i), i);
    EXPECT_EQ(parsed.LightsOf("k0"), 0u);
    EXPECT_EQ(parsed.LightsOf("k7"), 7u);
    parsed.Remember("k7", 99);  // known already: kept as it was, and not moved
    EXPECT_EQ(parsed.LightsOf("k7"), 7u);
    parsed.Remember("new", 3);
    EXPECT_EQ(parsed.size(), ParsedBundles::kKept);
    EXPECT_FALSE(parsed.LightsOf("k0").has_value());  // the oldest went
    EXPECT_EQ(parsed.LightsOf("k1"), 1u);
    EXPECT_EQ(parsed.LightsOf("new"), 3u);
}

}  // namespace
}  // namespace rayfarm::coordinator
