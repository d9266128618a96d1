#include <array>

#include "common/scene/sdl_file_parser.h"
#include "common/scene/suggest.h"

namespace rayfarm::scene::sdl {
namespace {

constexpr std::array kMaterialParams{
    ParamSpec{"ka", ParamType::kOneOrThree},
    ParamSpec{"kd", ParamType::kOneOrThree},
    ParamSpec{"ks", ParamType::kOneOrThree},
    ParamSpec{"phong", ParamType::kNumbers, 1},
    ParamSpec{"reflect", ParamType::kOneOrThree},
    ParamSpec{"transparency", ParamType::kOneOrThree},
    ParamSpec{"ior", ParamType::kNumbers, 1},
    ParamSpec{"gloss", ParamType::kNumbers, 1},
    ParamSpec{"translucency", ParamType::kNumbers, 1},
    ParamSpec{"two_sided", ParamType::kBool},
    ParamSpec{"texture", ParamType::kString},
    ParamSpec{"texture_wrap", ParamType::kName},
    ParamSpec{"texture_scale", ParamType::kNumbers, 2},
    ParamSpec{"texture_offset", ParamType::kNumbers, 2},
};

// The surface's reflectances and lobes, each checked before any is taken.
Status ReadSurface(const Params& params, Material& m) {
    for (const char* k : {"ka", "kd", "ks", "reflect", "phong", "gloss", "translucency"}) {
        RAYFARM_RETURN_IF_ERROR(CheckAtLeast(params.Find(k), k, 0));
    }
    if (const ParamValue* v = params.Find("transparency")) {
        RAYFARM_RETURN_IF_ERROR(CheckRange(*v, "transparency", 0, false, 1, false));
        m.transparency = v->vec3();
    }
    RAYFARM_RETURN_IF_ERROR(CheckAbove(params.Find("ior"), "ior", 0));
    if (const ParamValue* v = params.Find("ka")) m.ka = v->vec3();
    if (const ParamValue* v = params.Find("kd")) m.kd = v->vec3();
    if (const ParamValue* v = params.Find("ks")) m.ks = v->vec3();
    if (const ParamValue* v = params.Find("reflect")) m.reflectivity = v->vec3();
    if (const ParamValue* v = params.Find("phong")) m.phongExponent = v->number();
    if (const ParamValue* v = params.Find("ior")) m.ior = v->number();
    if (const ParamValue* v = params.Find("gloss")) m.gloss = v->number();
    if (const ParamValue* v = params.Find("translucency")) m.translucency = v->number();
    if (const ParamValue* v = params.Find("two_sided")) m.twoSided = v->boolean();
    return Status::Ok();
}

}  // namespace

Status FileParser::ParseMaterial(const Token& keyword) {
    const Token& nameToken = Next();
    if (nameToken.kind != TokenKind::kIdentifier) {
        return Unexpected(nameToken, "a material name after 'material'");
    }
    const std::string& name = nameToken.text;
    if (name == "default") {
        return ErrorAt(nameToken.loc,
                       "material 'default' is built in (grey diffuse); choose another name");
    }
    if (auto it = state_.materialIndex.find(name); it != state_.materialIndex.end()) {
        return ErrorAt(nameToken.loc, "material '" + name + "' is already defined at " +
                                          LocText(state_.materialLocs[it->second]));
    }
    Params params;
    Token block = keyword;
    block.text = "material " + name;
    RAYFARM_RETURN_IF_ERROR(ParseBlock(block, kMaterialParams, params));

    Material m;
    m.name = name;
    RAYFARM_RETURN_IF_ERROR(ReadSurface(params, m));
    if (const ParamValue* texture = params.Find("texture")) {
        TextureRef ref;
        RAYFARM_RETURN_IF_ERROR(ParseTexture(*texture, params, ref));
        m.texture = ref;
    } else {
        for (const char* k : {"texture_wrap", "texture_scale", "texture_offset"}) {
            if (const ParamValue* v = params.Find(k)) {
                return ErrorAt(v->keyLoc, std::string(k) + " needs a texture in the material");
            }
        }
    }

    const auto index = static_cast<uint32_t>(state_.scene.materials.size());
    state_.scene.materials.push_back(std::move(m));
    state_.materialIndex.emplace(name, index);
    state_.materialNames.push_back(name);
    state_.materialLocs.push_back(nameToken.loc);
    return Status::Ok();
}

// The image file of a material's texture and how it maps: wrap, scale and offset.
Status FileParser::ParseTexture(const ParamValue& file, const Params& params, TextureRef& ref) {
    RAYFARM_RETURN_IF_ERROR(ReadAsset(file, "texture", ref.path, nullptr));
    if (const ParamValue* v = params.Find("texture_wrap")) {
        static const std::vector<std::string> kWraps{"repeat", "clamp"};
        if (v->text() == "repeat") {
            ref.wrap = TextureWrap::kRepeat;
        } else if (v->text() == "clamp") {
            ref.wrap = TextureWrap::kClamp;
        } else {
            return ErrorAt(v->loc(), "texture_wrap must be repeat or clamp, got '" + v->text() +
                                         "'" + DidYouMean(v->text(), kWraps));
        }
    }
    if (const ParamValue* v = params.Find("texture_scale")) {
        for (size_t i = 0; i < 2; ++i) {
            if (v->number(i) == 0) {
                return ErrorAt(v->loc(i), "texture_scale must not be 0");
            }
        }
        ref.scale = v->vec2();
    }
    if (const ParamValue* v = params.Find("texture_offset")) ref.offset = v->vec2();
    return Status::Ok();
}

Status FileParser::LookUpMaterial(const Params& params, uint32_t& out) {
    const ParamValue* v = params.Find("material");
    if (v == nullptr) {
        out = 0;
        return Status::Ok();
    }
    auto it = state_.materialIndex.find(v->text());
    if (it == state_.materialIndex.end()) {
        std::string message = "undefined material '" + v->text() + "'";
        std::string suggestion = DidYouMean(v->text(), state_.materialNames);
        if (suggestion.empty()) message += " (materials must be defined before use)";
        return ErrorAt(v->loc(), message + suggestion);
    }
    out = it->second;
    return Status::Ok();
}

}  // namespace rayfarm::scene::sdl
