#pragma once

#include "common/geometry/ray.h"
#include "common/geometry/vec.h"

namespace rayfarm::render {

// Where a pinhole camera looks, in render space: its eye is the origin (see world.h), so only
// the point it looks at, its up direction and its field of view remain. Double precision: the
// camera is orthonormalised once, before anything is narrowed to float.
struct CameraDescription {
    Vec3d lookAt{0, 0, -1};
    Vec3d up{0, 1, 0};  // need not be unit or perpendicular to the view; Camera fixes it
    double verticalFovDegrees = 45;
};

// A pinhole camera in render space, where the eye sits at the origin (see world.h).
class Camera {
public:
    // `up` is orthonormalised against the view direction; it must not be parallel to it.
    Camera(const CameraDescription& description, int width, int height);

    // The primary ray through continuous film position (x, y) in pixels: (0, 0) is the
    // top-left corner of the image, (width, height) the bottom-right.
    // Inline: a pixel makes all its camera rays in one loop (Integrator::SamplePixel).
    Ray GenerateRay(float filmX, float filmY) const {
        const float sx = (2.0f * filmX * invWidth_ - 1.0f) * halfWidth_;
        const float sy = (1.0f - 2.0f * filmY * invHeight_) * halfHeight_;
        Ray ray;
        ray.origin = Vec3(0.0f);
        ray.direction = glm::normalize(forward_ + sx * right_ + sy * up_);
        return ray;
    }

private:
    Vec3 forward_, right_, up_;
    float halfWidth_ = 0, halfHeight_ = 0;  // of the image plane at distance 1
    float invWidth_ = 0, invHeight_ = 0;
};

}  // namespace rayfarm::render
