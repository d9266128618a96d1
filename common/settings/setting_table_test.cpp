#include "common/settings/setting_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

namespace rayfarm::settings {
namespace {

TEST(SettingTable, EveryDefaultIsAdmitted) {
    for (const Setting<int>* s : kIntegerSettings) EXPECT_TRUE(s->Admits(s->byDefault)) << s->flag;
    for (const Setting<float>* s : kFloatSettings) EXPECT_TRUE(s->Admits(s->byDefault)) << s->flag;
    for (const Setting<int>* s : kAdaptiveIntegerSettings) {
        EXPECT_TRUE(s->Admits(s->byDefault)) << s->flag;
    }
    EXPECT_TRUE(kNoiseThreshold.Admits(kNoiseThreshold.byDefault));
    EXPECT_TRUE(kSeed.Admits(kSeed.byDefault));
    EXPECT_EQ(std::string(kFilter.byDefault), kFilter.names[0]);
}

TEST(SettingTable, LimitsAreInclusiveAndRejectNan) {
    EXPECT_TRUE(kLightSamples.Admits(1));
    EXPECT_TRUE(kLightSamples.Admits(256));
    EXPECT_FALSE(kLightSamples.Admits(0));
    EXPECT_FALSE(kLightSamples.Admits(257));
    EXPECT_TRUE(kMaxDepth.Admits(0));
    EXPECT_FALSE(kFilterSigma.Admits(std::nanf("")));
    EXPECT_FALSE(kMinContribution.Admits(std::nextafter(1.0f, 2.0f)));
}

TEST(SettingTable, NamesAreUniqueInEachFrontEnd) {
    std::set<std::string> flags, keys, fields;
    auto add = [&](const char* flag, const char* key, const char* field) {
        EXPECT_TRUE(flags.insert(flag).second) << flag;
        if (key != nullptr) {
            EXPECT_TRUE(keys.insert(key).second) << key;
        }
        EXPECT_TRUE(fields.insert(field).second) << field;
    };
    for (const Setting<int>* s : kIntegerSettings) add(s->flag, s->sceneKey, s->wireField);
    for (const Setting<float>* s : kFloatSettings) add(s->flag, s->sceneKey, s->wireField);
    add(kSeed.flag, kSeed.sceneKey, kSeed.wireField);
    add(kFilter.flag, nullptr, kFilter.wireField);
    add(kCrop.flag, nullptr, kCrop.wireField);
    add(kAdaptive.flag, nullptr, kAdaptive.wireField);
    // The adaptive settings' wire fields live in the adaptive message: only their flags meet.
    for (const Setting<int>* s : kAdaptiveIntegerSettings) {
        EXPECT_TRUE(flags.insert(s->flag).second) << s->flag;
    }
    EXPECT_TRUE(flags.insert(kNoiseThreshold.flag).second);
}

// The largest frame the limits allow stays within the 2^28-pixel budget the wire check kept
// before the table, so a hostile job still cannot make a worker allocate more than 3 GiB.
TEST(SettingTable, LargestFrameStaysWithinThePixelBudget) {
    EXPECT_LE(int64_t(kWidth.max) * kHeight.max, int64_t(1) << 28);
}

}  // namespace
}  // namespace rayfarm::settings
