#include <cmath>

#include "common/scene/sdl_file_parser.h"

namespace rayfarm::scene::sdl {
namespace {

constexpr std::array kCameraParams{
    ParamSpec{"eye", ParamType::kNumbers, 3},
    ParamSpec{"look_at", ParamType::kNumbers, 3},
    ParamSpec{"up", ParamType::kNumbers, 3},
    ParamSpec{"fov", ParamType::kNumbers, 1},
};

}  // namespace

Status FileParser::ParseCamera(const Token& keyword) {
    RAYFARM_RETURN_IF_ERROR(ClaimSingleton(keyword));
    Params params;
    RAYFARM_RETURN_IF_ERROR(ParseBlock(keyword, kCameraParams, params));
    Camera& camera = state_.scene.camera;
    const ParamValue* eye = params.Find("eye");
    const ParamValue* lookAt = params.Find("look_at");
    const ParamValue* up = params.Find("up");
    const ParamValue* fov = params.Find("fov");
    if (eye) camera.eye = eye->vec3();
    if (lookAt) camera.lookAt = lookAt->vec3();
    if (up) RAYFARM_RETURN_IF_ERROR(CheckNonZeroVector(*up, "up", camera.up));
    if (fov) {
        RAYFARM_RETURN_IF_ERROR(CheckRange(*fov, "fov", 0, true, 180, true));
        camera.verticalFovDegrees = fov->number();
    }
    const Vec3d view = camera.lookAt - camera.eye;
    if (glm::length(view) == 0) {
        const FileLoc& loc = lookAt ? lookAt->loc() : eye ? eye->loc() : keyword.loc;
        return ErrorAt(loc, "look_at must differ from eye");
    }
    // sin of the angle between up and the view; below this the image's roll is undefined.
    const double sine = glm::length(glm::cross(glm::normalize(view), glm::normalize(camera.up)));
    if (sine < 1e-6) {
        return ErrorAt(up ? up->loc() : keyword.loc,
                       "up must not be parallel to the view direction (eye to look_at)");
    }
    return Status::Ok();
}

}  // namespace rayfarm::scene::sdl
