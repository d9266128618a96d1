#include "common/render/optics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rayfarm::render {
namespace {

Vec3 Incident(float degrees) {
    float a = glm::radians(degrees);
    return Vec3(std::sin(a), -std::cos(a), 0.0f);  // towards the surface y = 0
}

TEST(Optics, ReflectionKeepsTheAngle) {
    Vec3 r = Reflect(Incident(30), Vec3(0, 1, 0));
    EXPECT_NEAR(r.x, std::sin(glm::radians(30.0f)), 1e-6f);
    EXPECT_NEAR(r.y, std::cos(glm::radians(30.0f)), 1e-6f);
}

TEST(Optics, SnellsLawHoldsEnteringAndLeaving) {
    const Vec3 up(0, 1, 0);
    for (float degrees : {0.0f, 10.0f, 30.0f, 60.0f, 89.0f}) {
        for (float eta : {1.0f / 1.5f, 1.0f / 1.0001f, 1.0f, 1.0f / 4.0f}) {
            Vec3 t;
            ASSERT_TRUE(Refract(Incident(degrees), up, eta, &t));
            EXPECT_NEAR(glm::length(t), 1.0f, 1e-6f);
            EXPECT_LT(t.y, 0.0f);  // goes through
            EXPECT_NEAR(std::abs(t.x), eta * std::sin(glm::radians(degrees)), 2e-6f);
        }
    }
    Vec3 straight;
    ASSERT_TRUE(Refract(Incident(25), up, 1.0f, &straight));
    EXPECT_NEAR(straight.x, Incident(25).x, 1e-6f);  // ior 1 bends nothing
}

TEST(Optics, TotalInternalReflectionPastTheCriticalAngle) {
    const Vec3 up(0, 1, 0);
    const float eta = 1.5f;                                      // glass to air
    const float critical = glm::degrees(std::asin(1.0f / eta));  // 41.8 degrees
    Vec3 t;
    EXPECT_TRUE(Refract(Incident(critical - 1.0f), up, eta, &t));
    EXPECT_FALSE(Refract(Incident(critical + 1.0f), up, eta, &t));
    EXPECT_FALSE(Refract(Incident(89.9f), up, 4.0f, &t));
}

}  // namespace
}  // namespace rayfarm::render
