#include "common/render/ray_bounds.h"

#include <gtest/gtest.h>

#include <limits>

namespace rayfarm::render {
namespace {

TEST(RayBoundsTest, DeepTreesSaturateAndNoEyeRayMeansNoRays) {
    RenderSettings settings;
    settings.maxDepth = 1000;
    const RayCounts deep = MostRaysPerCameraRay(settings, 3);
    EXPECT_EQ(deep.reflection, std::numeric_limits<uint64_t>::max());
    EXPECT_EQ(deep.shadow, std::numeric_limits<uint64_t>::max());
    settings.maxDepth = 0;
    EXPECT_EQ(MostRaysPerCameraRay(settings, 3).total(), 0u);
    settings.maxDepth = 1;
    settings.lightSamples = 0;  // a spherical light still fires one
    const RayCounts direct = MostRaysPerCameraRay(settings, 2);
    EXPECT_EQ(direct.camera, 1u);
    EXPECT_EQ(direct.reflection + direct.refraction, 0u);
    EXPECT_EQ(direct.shadow, 2u * 65u);
}

}  // namespace
}  // namespace rayfarm::render
