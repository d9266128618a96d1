#include <array>

#include "common/scene/sdl_file_parser.h"

namespace rayfarm::scene::sdl {
namespace {

constexpr std::array kLightParams{
    ParamSpec{"center", ParamType::kNumbers, 3, true},
    ParamSpec{"radius", ParamType::kNumbers, 1},
    ParamSpec{"color", ParamType::kOneOrThree},
    ParamSpec{"intensity", ParamType::kNumbers, 1},
};
constexpr std::array kOverrideParams{
    ParamSpec{"light_radius", ParamType::kNumbers, 1},
    ParamSpec{"gloss", ParamType::kNumbers, 1},
    ParamSpec{"translucency", ParamType::kNumbers, 1},
};

}  // namespace

Status FileParser::ParseLight(const Token& keyword) {
    Params params;
    RAYFARM_RETURN_IF_ERROR(ParseBlock(keyword, kLightParams, params));
    Light light;
    light.center = params.Required("center").vec3();
    RAYFARM_RETURN_IF_ERROR(CheckAtLeast(params.Find("radius"), "light radius", 0));
    RAYFARM_RETURN_IF_ERROR(CheckAtLeast(params.Find("color"), "light color", 0));
    RAYFARM_RETURN_IF_ERROR(CheckAtLeast(params.Find("intensity"), "light intensity", 0));
    if (const ParamValue* v = params.Find("radius")) light.radius = v->number();
    Vec3d color(1, 1, 1);
    double intensity = 1;
    if (const ParamValue* v = params.Find("color")) color = v->vec3();
    if (const ParamValue* v = params.Find("intensity")) intensity = v->number();
    light.intensity = color * intensity;
    state_.scene.lights.push_back(light);
    return Status::Ok();
}

// Adjusts what is defined so far: gives every light a radius (soft shadows), every
// mirror a gloss, every transparent material a translucency. For scenes written without
// the renderer's stochastic features in mind, NFF ones above all.
Status FileParser::ParseOverride(const Token& keyword) {
    Params params;
    RAYFARM_RETURN_IF_ERROR(ParseBlock(keyword, kOverrideParams, params));
    RAYFARM_RETURN_IF_ERROR(CheckAtLeast(params.Find("light_radius"), "light_radius", 0));
    RAYFARM_RETURN_IF_ERROR(CheckAtLeast(params.Find("gloss"), "gloss", 0));
    RAYFARM_RETURN_IF_ERROR(CheckAtLeast(params.Find("translucency"), "translucency", 0));
    Scene& scene = state_.scene;
    if (const ParamValue* v = params.Find("light_radius")) {
        for (Light& l : scene.lights) l.radius = v->number();
    }
    for (Material& m : scene.materials) {
        const ParamValue* gloss = params.Find("gloss");
        if (gloss && m.reflectivity != Vec3d(0.0)) m.gloss = gloss->number();
        const ParamValue* translucency = params.Find("translucency");
        if (translucency && m.transparency != Vec3d(0.0)) m.translucency = translucency->number();
    }
    return Status::Ok();
}

}  // namespace rayfarm::scene::sdl
