#include <array>

#include "common/scene/sdl_file_parser.h"
#include "common/settings/setting_table.h"

namespace rayfarm::scene::sdl {
namespace {

// The render settings a scene may carry, each with its field; their limits are the command
// line's and the wire's (common/settings/setting_table.h).
struct ImageField {
    const settings::Setting<int>* setting;
    std::optional<int> ImageSettings::*field;
};
constexpr std::array kImageFields{
    ImageField{&settings::kWidth, &ImageSettings::width},
    ImageField{&settings::kHeight, &ImageSettings::height},
    ImageField{&settings::kSamplesPerAxis, &ImageSettings::samples},
    ImageField{&settings::kMaxDepth, &ImageSettings::maxDepth},
    ImageField{&settings::kLightSamples, &ImageSettings::lightSamples},
};
constexpr std::array kImageParams{
    ParamSpec{settings::kWidth.sceneKey, ParamType::kInteger},
    ParamSpec{settings::kHeight.sceneKey, ParamType::kInteger},
    ParamSpec{settings::kSamplesPerAxis.sceneKey, ParamType::kInteger},
    ParamSpec{settings::kMaxDepth.sceneKey, ParamType::kInteger},
    ParamSpec{settings::kLightSamples.sceneKey, ParamType::kInteger},
};

}  // namespace

Status FileParser::ParseImage(const Token& keyword) {
    RAYFARM_RETURN_IF_ERROR(ClaimSingleton(keyword));
    Params params;
    RAYFARM_RETURN_IF_ERROR(ParseBlock(keyword, kImageParams, params));
    ImageSettings& image = state_.scene.image;
    for (const ImageField& f : kImageFields) {
        const ParamValue* v = params.Find(f.setting->sceneKey);
        if (v == nullptr) continue;
        RAYFARM_RETURN_IF_ERROR(
            CheckRange(*v, f.setting->sceneKey, f.setting->min, false, f.setting->max, false));
        image.*f.field = static_cast<int>(v->number());
    }
    return Status::Ok();
}

}  // namespace rayfarm::scene::sdl
