#include "common/render/camera.h"

#include <cmath>

namespace rayfarm::render {

Camera::Camera(const CameraDescription& description, int width, int height) {
    // Orthonormalise in double precision. The eye is the origin, so lookAt is the view
    // direction itself.
    Vec3d forward = glm::normalize(description.lookAt);
    Vec3d right = glm::normalize(glm::cross(forward, description.up));
    Vec3d up = glm::cross(right, forward);
    forward_ = Vec3(forward);
    right_ = Vec3(right);
    up_ = Vec3(up);
    double halfHeight = std::tan(glm::radians(description.verticalFovDegrees) * 0.5);
    halfHeight_ = float(halfHeight);
    halfWidth_ = float(halfHeight * double(width) / double(height));
    invWidth_ = 1.0f / float(width);
    invHeight_ = 1.0f / float(height);
}

}  // namespace rayfarm::render
