#include "common/scene/sdl_parser.h"

#include <array>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "common/scene/file_loc.h"
#include "common/scene/load_scene.h"
#include "common/scene/nff_parser.h"
#include "common/scene/obj_loader.h"
#include "common/scene/sdl_tokenizer.h"
#include "common/scene/suggest.h"
#include "common/settings/setting_table.h"

namespace rayfarm::scene {
namespace {

constexpr size_t kMaxIncludeDepth = 32;

std::string LocText(const FileLoc& loc) {
    return loc.file + ":" + std::to_string(loc.line) + ":" + std::to_string(loc.column);
}

// --- Block parameters -------------------------------------------------------------------

enum class ParamType {
    kNumbers,     // exactly `count` numbers
    kOneOrThree,  // one number (grey / uniform) or three
    kInteger,
    kBool,    // true | false
    kString,  // a quoted file name
    kName,    // an identifier (material name, enumeration value)
};

struct ParamSpec {
    const char* name;
    ParamType type;
    int count = 1;  // for kNumbers
    bool required = false;
};

// A parameter as written: the key's location and the value tokens, so every check can point
// at the exact value it rejects.
struct ParamValue {
    FileLoc keyLoc;
    std::vector<Token> values;

    const FileLoc& loc(size_t i = 0) const { return values[i].loc; }
    double number(size_t i = 0) const { return values[i].number; }
    const std::string& text() const { return values[0].text; }
    Vec3d vec3() const {
        if (values.size() == 1) return Vec3d(values[0].number);
        return Vec3d(values[0].number, values[1].number, values[2].number);
    }
    Vec2d vec2() const { return Vec2d(values[0].number, values[1].number); }
    bool boolean() const { return values[0].text == "true"; }
};

class Params {
public:
    const ParamValue* Find(const std::string& name) const {
        auto it = values_.find(name);
        return it == values_.end() ? nullptr : &it->second;
    }
    bool Has(const std::string& name) const { return Find(name) != nullptr; }
    // A parameter ParseBlock has checked is present (ParamSpec::required).
    const ParamValue& Required(const std::string& name) const {
        const ParamValue* value = Find(name);
        RAYFARM_CHECK(value != nullptr);
        return *value;
    }
    std::map<std::string, ParamValue>& values() { return values_; }

private:
    std::map<std::string, ParamValue> values_;
};

constexpr std::array kCameraParams{
    ParamSpec{"eye", ParamType::kNumbers, 3},
    ParamSpec{"look_at", ParamType::kNumbers, 3},
    ParamSpec{"up", ParamType::kNumbers, 3},
    ParamSpec{"fov", ParamType::kNumbers, 1},
};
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
constexpr std::array kOverrideParams{
    ParamSpec{"light_radius", ParamType::kNumbers, 1},
    ParamSpec{"gloss", ParamType::kNumbers, 1},
    ParamSpec{"translucency", ParamType::kNumbers, 1},
};
constexpr std::array kLightParams{
    ParamSpec{"center", ParamType::kNumbers, 3, true},
    ParamSpec{"radius", ParamType::kNumbers, 1},
    ParamSpec{"color", ParamType::kOneOrThree},
    ParamSpec{"intensity", ParamType::kNumbers, 1},
};
constexpr std::array kSphereParams{
    ParamSpec{"center", ParamType::kNumbers, 3, true},
    ParamSpec{"radius", ParamType::kNumbers, 1, true},
    ParamSpec{"material", ParamType::kName},
};
constexpr std::array kPlaneParams{
    ParamSpec{"point", ParamType::kNumbers, 3, true},
    ParamSpec{"normal", ParamType::kNumbers, 3, true},
    ParamSpec{"u_axis", ParamType::kNumbers, 3},
    ParamSpec{"material", ParamType::kName},
};
constexpr std::array kTriangleParams{
    ParamSpec{"vertices", ParamType::kNumbers, 9, true},
    ParamSpec{"normals", ParamType::kNumbers, 9},
    ParamSpec{"uvs", ParamType::kNumbers, 6},
    ParamSpec{"material", ParamType::kName},
};
constexpr std::array kMeshParams{
    ParamSpec{"file", ParamType::kString, 1, true}, ParamSpec{"scale", ParamType::kOneOrThree},
    ParamSpec{"rotate", ParamType::kNumbers, 3},    ParamSpec{"translate", ParamType::kNumbers, 3},
    ParamSpec{"smooth", ParamType::kBool},          ParamSpec{"material", ParamType::kName},
};
constexpr std::array kConeParams{
    ParamSpec{"base", ParamType::kNumbers, 3, true},
    ParamSpec{"base_radius", ParamType::kNumbers, 1, true},
    ParamSpec{"apex", ParamType::kNumbers, 3, true},
    ParamSpec{"apex_radius", ParamType::kNumbers, 1, true},
    ParamSpec{"material", ParamType::kName},
};

const std::vector<std::string>& TopLevelKeywords() {
    static const std::vector<std::string> kKeywords{"include", "camera",   "image", "background",
                                                    "ambient", "material", "light", "sphere",
                                                    "plane",   "triangle", "mesh",  "cone", "override"};
    return kKeywords;
}

// Shortest round-trip text of a value for messages ("-1", "0.5").
std::string NumberText(double value) {
    std::ostringstream out;
    out << value;
    return out.str();
}

// --- Shared state across the files of one scene ----------------------------------------------

struct ParseState {
    explicit ParseState(FileSource& f) : files(f) {}

    FileSource& files;
    Scene scene;
    std::map<std::string, uint32_t> materialIndex;
    std::vector<std::string> materialNames;  // definition order, for suggestions
    std::vector<FileLoc> materialLocs;
    std::set<std::string> texturesRead;
    std::vector<std::string> includeStack;      // resolved names, outermost first
    std::map<std::string, FileLoc> singletons;  // camera, image, background, ambient
};

class FileParser {
public:
    FileParser(ParseState& state, std::vector<Token> tokens, std::string name)
        : state_(state), tokens_(std::move(tokens)), name_(std::move(name)) {}

    Status Run() {
        while (Peek().kind != TokenKind::kEnd) RAYFARM_RETURN_IF_ERROR(ParseStatement());
        return Status::Ok();
    }

private:
    const Token& Peek() const { return tokens_[pos_]; }
    const Token& Next() {
        const Token& token = tokens_[pos_];
        if (token.kind != TokenKind::kEnd) ++pos_;
        return token;
    }

    static Status Unexpected(const Token& got, const std::string& what) {
        return ErrorAt(got.loc, "expected " + what + ", got " + DescribeToken(got));
    }

    // A number token; `what` names it for the message. `nan` and `inf` are names to the
    // tokenizer, so they are caught here with a message that says why they do not count.
    Status ReadNumber(const std::string& what, Token& out) {
        const Token& token = Next();
        if (token.kind == TokenKind::kNumber) {
            out = token;
            return Status::Ok();
        }
        if (token.kind == TokenKind::kIdentifier) {
            std::string lower;
            for (char c : token.text)
                lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            if (lower == "nan" || lower == "inf" || lower == "infinity") {
                return Unexpected(token, "a finite number");
            }
        }
        return Unexpected(token, what);
    }

    Status ParseStatement() {
        const Token& keyword = Next();
        if (keyword.kind != TokenKind::kIdentifier) {
            return Unexpected(keyword, "a statement such as 'sphere' or 'material'");
        }
        const std::string& k = keyword.text;
        if (k == "include") return ParseInclude(keyword);
        if (k == "camera") return ParseCamera(keyword);
        if (k == "image") return ParseImage(keyword);
        if (k == "background") return ParseTopLevelColor(keyword, state_.scene.background);
        if (k == "ambient") return ParseTopLevelColor(keyword, state_.scene.ambient);
        if (k == "material") return ParseMaterial(keyword);
        if (k == "light") return ParseLight(keyword);
        if (k == "sphere") return ParseSphere(keyword);
        if (k == "plane") return ParsePlane(keyword);
        if (k == "triangle") return ParseTriangle(keyword);
        if (k == "mesh") return ParseMesh(keyword);
        if (k == "cone") return ParseCone(keyword);
        if (k == "override") return ParseOverride(keyword);
        return ErrorAt(keyword.loc,
                       "unknown keyword '" + k + "'" + DidYouMean(k, TopLevelKeywords()));
    }

    // camera, image, background and ambient describe the whole scene: a second one is
    // almost certainly a mistake (an include repeating the camera, say), so say where the
    // first one is rather than silently letting one win.
    Status ClaimSingleton(const Token& keyword) {
        auto [it, inserted] = state_.singletons.try_emplace(keyword.text, keyword.loc);
        if (inserted) return Status::Ok();
        return ErrorAt(keyword.loc,
                       "'" + keyword.text + "' given twice (first at " + LocText(it->second) + ")");
    }

    template <size_t N>
    Status ParseBlock(const Token& keyword, const std::array<ParamSpec, N>& specs, Params& out) {
        const std::string& block = keyword.text;
        const Token& open = Next();
        if (open.kind != TokenKind::kOpenBrace) return Unexpected(open, "'{' after " + block);
        std::vector<std::string> names;
        for (const ParamSpec& spec : specs) names.emplace_back(spec.name);
        for (;;) {
            const Token& key = Next();
            if (key.kind == TokenKind::kCloseBrace) break;
            if (key.kind == TokenKind::kEnd) {
                return Unexpected(key,
                                  "'}' to close the " + block + " opened at " + LocText(open.loc));
            }
            if (key.kind != TokenKind::kIdentifier) {
                return Unexpected(key, "a parameter name of " + block + " or '}'");
            }
            const ParamSpec* spec = nullptr;
            for (const ParamSpec& s : specs) {
                if (key.text == s.name) spec = &s;
            }
            if (spec == nullptr) {
                return ErrorAt(key.loc, "unknown parameter '" + key.text + "' in " + block +
                                            DidYouMean(key.text, names));
            }
            if (const ParamValue* first = out.Find(key.text)) {
                return ErrorAt(key.loc, "duplicate parameter '" + key.text + "' in " + block +
                                            " (first given at " + LocText(first->keyLoc) + ")");
            }
            ParamValue value;
            value.keyLoc = key.loc;
            RAYFARM_RETURN_IF_ERROR(ParseValue(*spec, value));
            out.values().emplace(key.text, std::move(value));
        }
        for (const ParamSpec& spec : specs) {
            if (spec.required && !out.Has(spec.name)) {
                return ErrorAt(keyword.loc,
                               "missing parameter '" + std::string(spec.name) + "' in " + block);
            }
        }
        return Status::Ok();
    }

    Status ParseValue(const ParamSpec& spec, ParamValue& value) {
        const std::string name = std::string("'") + spec.name + "'";
        Token token;
        switch (spec.type) {
            case ParamType::kNumbers:
                for (int i = 0; i < spec.count; ++i) {
                    const std::string what = spec.count == 1
                                                 ? "a number for " + name
                                                 : "number " + std::to_string(i + 1) + " of " +
                                                       std::to_string(spec.count) + " for " + name;
                    RAYFARM_RETURN_IF_ERROR(ReadNumber(what, token));
                    value.values.push_back(token);
                }
                return Status::Ok();
            case ParamType::kOneOrThree:
                RAYFARM_RETURN_IF_ERROR(ReadNumber("a number for " + name, token));
                value.values.push_back(token);
                // A second number means the RGB (or XYZ) form: then a third must follow.
                if (Peek().kind != TokenKind::kNumber) return Status::Ok();
                for (int i = 2; i <= 3; ++i) {
                    RAYFARM_RETURN_IF_ERROR(
                        ReadNumber("number " + std::to_string(i) + " of 3 for " + name, token));
                    value.values.push_back(token);
                }
                return Status::Ok();
            case ParamType::kInteger: {
                RAYFARM_RETURN_IF_ERROR(ReadNumber("an integer for " + name, token));
                const double v = token.number;
                if (v != std::floor(v) || std::abs(v) > 2e9) {
                    return Unexpected(token, "an integer for " + name);
                }
                value.values.push_back(token);
                return Status::Ok();
            }
            case ParamType::kBool: {
                const Token& t = Next();
                if (t.kind != TokenKind::kIdentifier || (t.text != "true" && t.text != "false")) {
                    return Unexpected(t, "true or false for " + name);
                }
                value.values.push_back(t);
                return Status::Ok();
            }
            case ParamType::kString: {
                const Token& t = Next();
                if (t.kind != TokenKind::kString) {
                    return Unexpected(t, "a quoted file name for " + name);
                }
                if (t.text.empty()) return ErrorAt(t.loc, "empty file name for " + name);
                value.values.push_back(t);
                return Status::Ok();
            }
            case ParamType::kName: {
                const Token& t = Next();
                if (t.kind != TokenKind::kIdentifier) return Unexpected(t, "a name for " + name);
                value.values.push_back(t);
                return Status::Ok();
            }
        }
        return Status::Ok();
    }

    // --- value checks, each pointing at the value it rejects ---

    static Status CheckRange(const ParamValue& v, const std::string& what, double low, bool lowOpen,
                             double high, bool highOpen) {
        for (size_t i = 0; i < v.values.size(); ++i) {
            const double x = v.number(i);
            const bool belowLow = lowOpen ? x <= low : x < low;
            const bool aboveHigh = highOpen ? x >= high : x > high;
            if (belowLow || aboveHigh) {
                std::string range;
                if (std::isinf(high)) {
                    range = (lowOpen ? "> " : ">= ") + NumberText(low);
                } else {
                    range = std::string("in ") + (lowOpen ? "(" : "[") + NumberText(low) + ", " +
                            NumberText(high) + (highOpen ? ")" : "]");
                }
                return ErrorAt(v.loc(i), what + " must be " + range + ", got " + v.values[i].text);
            }
        }
        return Status::Ok();
    }
    static Status CheckAtLeast(const ParamValue* v, const std::string& what, double low) {
        if (v == nullptr) return Status::Ok();
        return CheckRange(*v, what, low, false, INFINITY, true);
    }
    static Status CheckAbove(const ParamValue* v, const std::string& what, double low) {
        if (v == nullptr) return Status::Ok();
        return CheckRange(*v, what, low, true, INFINITY, true);
    }
    static Status CheckNonZeroVector(const ParamValue& v, const std::string& what, Vec3d& out) {
        out = v.vec3();
        if (glm::length(out) == 0) return ErrorAt(v.loc(), what + " must not be zero-length");
        return Status::Ok();
    }

    Status LookUpMaterial(const Params& params, uint32_t& out) {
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

    // --- statements ---

    Status ParseInclude(const Token& keyword) {
        const Token& path = Next();
        if (path.kind != TokenKind::kString)
            return Unexpected(path, "a quoted file name to include");
        const std::string resolved = state_.files.Resolve(name_, path.text);
        auto& stack = state_.includeStack;
        for (size_t i = 0; i < stack.size(); ++i) {
            if (stack[i] != resolved) continue;
            std::string chain;
            for (size_t j = i; j < stack.size(); ++j) chain += stack[j] + " -> ";
            return ErrorAt(path.loc, "include cycle: " + chain + resolved);
        }
        if (stack.size() >= kMaxIncludeDepth) {
            return ErrorAt(keyword.loc, "includes nest deeper than " +
                                            std::to_string(kMaxIncludeDepth) + " files");
        }
        Expected<std::string> text = state_.files.Read(resolved);
        if (!text) {
            return ErrorAt(path.loc, "cannot read included file \"" + path.text +
                                         "\": " + text.status().message());
        }
        if (FormatFromPath(resolved) == SceneFormat::kNff) return MergeNff(keyword, *text, resolved);
        return ParseFileText(state_, *text, resolved);
    }

    // An NFF scene included into SDL, so that the renderer's own settings (samples, a light
    // radius, gloss: NFF has none of them) can be added around a benchmark scene left as it
    // is. Its camera, background and ambient count as given at the include; its materials
    // keep their names (f0, f1, ...) for later statements to use.
    Status MergeNff(const Token& keyword, const std::string& text, const std::string& resolved) {
        Expected<Scene> nff = ParseNffText(text, resolved);
        if (!nff) return nff.status();
        Scene& scene = state_.scene;
        for (const char* singleton : {"camera", "background", "ambient"}) {
            Token claim = keyword;
            claim.text = singleton;
            RAYFARM_RETURN_IF_ERROR(ClaimSingleton(claim));
        }
        scene.camera = nff->camera;
        scene.background = nff->background;
        scene.ambient = nff->ambient;
        auto keep = [](std::optional<int>& mine, const std::optional<int>& theirs) {
            if (!mine) mine = theirs;
        };
        keep(scene.image.width, nff->image.width);
        keep(scene.image.height, nff->image.height);
        keep(scene.image.samples, nff->image.samples);
        keep(scene.image.maxDepth, nff->image.maxDepth);
        keep(scene.image.lightSamples, nff->image.lightSamples);

        const uint32_t base = static_cast<uint32_t>(scene.materials.size());
        for (const Material& m : nff->materials) {
            if (auto it = state_.materialIndex.find(m.name); it != state_.materialIndex.end()) {
                return ErrorAt(keyword.loc, "material '" + m.name + "' of " + resolved +
                                                " is already defined at " +
                                                LocText(state_.materialLocs[it->second]));
            }
            state_.materialIndex.emplace(m.name, static_cast<uint32_t>(scene.materials.size()));
            state_.materialNames.push_back(m.name);
            state_.materialLocs.push_back(keyword.loc);
            scene.materials.push_back(m);
        }
        for (Light& l : nff->lights) scene.lights.push_back(l);
        for (Sphere& x : nff->spheres) {
            x.material += base;
            scene.spheres.push_back(x);
        }
        for (Plane& x : nff->planes) {
            x.material += base;
            scene.planes.push_back(x);
        }
        for (Mesh& x : nff->meshes) {
            x.material += base;
            scene.meshes.push_back(std::move(x));
        }
        for (Cone& x : nff->cones) {
            x.material += base;
            scene.cones.push_back(x);
        }
        return Status::Ok();
    }

    // Adjusts what is defined so far: gives every light a radius (soft shadows), every
    // mirror a gloss, every transparent material a translucency. For scenes written without
    // the renderer's stochastic features in mind, NFF ones above all.
    Status ParseOverride(const Token& keyword) {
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

    Status ParseTopLevelColor(const Token& keyword, Vec3d& out) {
        RAYFARM_RETURN_IF_ERROR(ClaimSingleton(keyword));
        ParamValue value;
        value.keyLoc = keyword.loc;
        RAYFARM_RETURN_IF_ERROR(
            ParseValue(ParamSpec{keyword.text.c_str(), ParamType::kNumbers, 3}, value));
        RAYFARM_RETURN_IF_ERROR(CheckAtLeast(&value, keyword.text, 0));
        out = value.vec3();
        return Status::Ok();
    }

    Status ParseCamera(const Token& keyword) {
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
        const double sine =
            glm::length(glm::cross(glm::normalize(view), glm::normalize(camera.up)));
        if (sine < 1e-6) {
            return ErrorAt(up ? up->loc() : keyword.loc,
                           "up must not be parallel to the view direction (eye to look_at)");
        }
        return Status::Ok();
    }

    Status ParseImage(const Token& keyword) {
        RAYFARM_RETURN_IF_ERROR(ClaimSingleton(keyword));
        Params params;
        RAYFARM_RETURN_IF_ERROR(ParseBlock(keyword, kImageParams, params));
        ImageSettings& image = state_.scene.image;
        for (const ImageField& f : kImageFields) {
            const ParamValue* v = params.Find(f.setting->sceneKey);
            if (v == nullptr) continue;
            RAYFARM_RETURN_IF_ERROR(CheckRange(*v, f.setting->sceneKey, f.setting->min, false,
                                               f.setting->max, false));
            image.*f.field = static_cast<int>(v->number());
        }
        return Status::Ok();
    }

    Status ParseMaterial(const Token& keyword) {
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

        const ParamValue* texture = params.Find("texture");
        if (texture == nullptr) {
            for (const char* k : {"texture_wrap", "texture_scale", "texture_offset"}) {
                if (const ParamValue* v = params.Find(k)) {
                    return ErrorAt(v->keyLoc, std::string(k) + " needs a texture in the material");
                }
            }
        } else {
            TextureRef ref;
            RAYFARM_RETURN_IF_ERROR(ReadAsset(*texture, "texture", ref.path, nullptr));
            if (const ParamValue* v = params.Find("texture_wrap")) {
                static const std::vector<std::string> kWraps{"repeat", "clamp"};
                if (v->text() == "repeat") {
                    ref.wrap = TextureWrap::kRepeat;
                } else if (v->text() == "clamp") {
                    ref.wrap = TextureWrap::kClamp;
                } else {
                    return ErrorAt(v->loc(), "texture_wrap must be repeat or clamp, got '" +
                                                 v->text() + "'" + DidYouMean(v->text(), kWraps));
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
            m.texture = ref;
        }

        const auto index = static_cast<uint32_t>(state_.scene.materials.size());
        state_.scene.materials.push_back(std::move(m));
        state_.materialIndex.emplace(name, index);
        state_.materialNames.push_back(name);
        state_.materialLocs.push_back(nameToken.loc);
        return Status::Ok();
    }

    // Resolves and reads a file named in the scene. Textures are only checked here (the
    // renderer decodes them), and read once however many materials share them.
    Status ReadAsset(const ParamValue& v, const std::string& kind, std::string& resolved,
                     std::string* bytes) {
        resolved = state_.files.Resolve(name_, v.text());
        if (bytes == nullptr && state_.texturesRead.count(resolved) != 0) return Status::Ok();
        Expected<std::string> content = state_.files.Read(resolved);
        if (!content) {
            return ErrorAt(v.loc(), "cannot read " + kind + " \"" + v.text() +
                                        "\": " + content.status().message());
        }
        if (bytes == nullptr) {
            state_.texturesRead.insert(resolved);
        } else {
            *bytes = std::move(*content);
        }
        return Status::Ok();
    }

    Status ParseLight(const Token& keyword) {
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

    Status ParseSphere(const Token& keyword) {
        Params params;
        RAYFARM_RETURN_IF_ERROR(ParseBlock(keyword, kSphereParams, params));
        Sphere sphere;
        sphere.center = params.Required("center").vec3();
        RAYFARM_RETURN_IF_ERROR(CheckAbove(params.Find("radius"), "sphere radius", 0));
        sphere.radius = params.Required("radius").number();
        RAYFARM_RETURN_IF_ERROR(LookUpMaterial(params, sphere.material));
        state_.scene.spheres.push_back(sphere);
        return Status::Ok();
    }

    Status ParsePlane(const Token& keyword) {
        Params params;
        RAYFARM_RETURN_IF_ERROR(ParseBlock(keyword, kPlaneParams, params));
        Plane plane;
        plane.point = params.Required("point").vec3();
        RAYFARM_RETURN_IF_ERROR(
            CheckNonZeroVector(params.Required("normal"), "normal", plane.normal));
        plane.normal = glm::normalize(plane.normal);
        Vec3d u;
        if (const ParamValue* v = params.Find("u_axis")) {
            RAYFARM_RETURN_IF_ERROR(CheckNonZeroVector(*v, "u_axis", u));
            // Gram-Schmidt: keep only the part of u_axis in the plane.
            const Vec3d inPlane = u - plane.normal * glm::dot(u, plane.normal);
            if (glm::length(inPlane) < 1e-6 * glm::length(u)) {
                return ErrorAt(v->loc(), "u_axis must not be parallel to the normal");
            }
            u = inPlane;
        } else {
            // The world x axis projected into the plane, or z when the normal is close to x:
            // predictable for the usual floors and walls, and never near-degenerate since the
            // chosen axis is at least ~25 degrees away from the normal.
            const Vec3d axis = std::abs(plane.normal.x) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 0, 1);
            u = axis - plane.normal * glm::dot(axis, plane.normal);
        }
        plane.uAxis = glm::normalize(u);
        plane.vAxis = glm::cross(plane.normal, plane.uAxis);
        RAYFARM_RETURN_IF_ERROR(LookUpMaterial(params, plane.material));
        state_.scene.planes.push_back(plane);
        return Status::Ok();
    }

    Status ParseTriangle(const Token& keyword) {
        Params params;
        RAYFARM_RETURN_IF_ERROR(ParseBlock(keyword, kTriangleParams, params));
        Mesh mesh;
        mesh.name = "triangle";
        const ParamValue& vertices = params.Required("vertices");
        for (size_t i = 0; i < 3; ++i) {
            mesh.positions.emplace_back(vertices.number(3 * i), vertices.number(3 * i + 1),
                                        vertices.number(3 * i + 2));
        }
        if (const ParamValue* v = params.Find("normals")) {
            for (size_t i = 0; i < 3; ++i) {
                const Vec3d n(v->number(3 * i), v->number(3 * i + 1), v->number(3 * i + 2));
                if (glm::length(n) == 0) {
                    return ErrorAt(v->loc(3 * i), "normal " + std::to_string(i + 1) +
                                                      " of the triangle must not be zero-length");
                }
                mesh.normals.push_back(glm::normalize(n));
            }
        }
        if (const ParamValue* v = params.Find("uvs")) {
            for (size_t i = 0; i < 3; ++i)
                mesh.uvs.emplace_back(v->number(2 * i), v->number(2 * i + 1));
        }
        mesh.indices = {0, 1, 2};
        RAYFARM_RETURN_IF_ERROR(LookUpMaterial(params, mesh.material));
        state_.scene.meshes.push_back(std::move(mesh));
        return Status::Ok();
    }

    Status ParseMesh(const Token& keyword) {
        Params params;
        RAYFARM_RETURN_IF_ERROR(ParseBlock(keyword, kMeshParams, params));
        MeshTransform transform;
        if (const ParamValue* v = params.Find("scale")) {
            for (size_t i = 0; i < v->values.size(); ++i) {
                if (v->number(i) == 0) {
                    return ErrorAt(v->loc(i), "mesh scale must not be 0 (it flattens the mesh)");
                }
            }
            transform.scale = v->vec3();
        }
        if (const ParamValue* v = params.Find("rotate")) transform.rotateDegrees = v->vec3();
        if (const ParamValue* v = params.Find("translate")) transform.translate = v->vec3();
        MeshNormals normals = MeshNormals::kFromFile;
        if (const ParamValue* v = params.Find("smooth")) {
            normals = v->boolean() ? MeshNormals::kSmooth : MeshNormals::kFlat;
        }
        uint32_t material = 0;
        RAYFARM_RETURN_IF_ERROR(LookUpMaterial(params, material));

        const ParamValue& file = params.Required("file");
        std::string resolved;
        std::string bytes;
        RAYFARM_RETURN_IF_ERROR(ReadAsset(file, "mesh", resolved, &bytes));
        Expected<Mesh> mesh = LoadObjMesh(bytes, resolved, transform, normals);
        if (!mesh) {
            return ErrorAt(file.loc(),
                           "cannot load mesh \"" + file.text() + "\": " + mesh.status().message());
        }
        mesh->material = material;
        state_.scene.meshes.push_back(std::move(*mesh));
        return Status::Ok();
    }

    Status ParseCone(const Token& keyword) {
        Params params;
        RAYFARM_RETURN_IF_ERROR(ParseBlock(keyword, kConeParams, params));
        Cone cone;
        cone.base = params.Required("base").vec3();
        cone.apex = params.Required("apex").vec3();
        RAYFARM_RETURN_IF_ERROR(CheckAtLeast(params.Find("base_radius"), "base_radius", 0));
        RAYFARM_RETURN_IF_ERROR(CheckAtLeast(params.Find("apex_radius"), "apex_radius", 0));
        cone.baseRadius = params.Required("base_radius").number();
        cone.apexRadius = params.Required("apex_radius").number();
        if (cone.baseRadius == 0 && cone.apexRadius == 0) {
            return ErrorAt(params.Required("apex_radius").loc(),
                           "a cone needs a radius > 0 at one end at least");
        }
        if (cone.base == cone.apex) {
            return ErrorAt(params.Required("apex").loc(), "cone apex must differ from its base");
        }
        RAYFARM_RETURN_IF_ERROR(LookUpMaterial(params, cone.material));
        state_.scene.cones.push_back(cone);
        return Status::Ok();
    }

public:
    // Tokenizes and parses one file into `state`; used for the top-level file and every
    // include, with the include stack tracking the chain for cycle detection.
    static Status ParseFileText(ParseState& state, const std::string& text,
                                const std::string& name) {
        Expected<std::vector<Token>> tokens = TokenizeSdl(text, name);
        if (!tokens) return tokens.status();
        state.includeStack.push_back(name);
        Status status = FileParser(state, std::move(*tokens), name).Run();
        state.includeStack.pop_back();
        return status;
    }

private:
    ParseState& state_;
    std::vector<Token> tokens_;
    std::string name_;
    size_t pos_ = 0;
};

}  // namespace

Expected<Scene> ParseSdlText(const std::string& text, const std::string& name, FileSource& files) {
    ParseState state(files);
    state.scene.sourceName = name;
    Material builtIn;
    builtIn.name = "default";
    state.scene.materials.push_back(builtIn);
    state.materialIndex.emplace("default", 0);
    state.materialNames.push_back("default");
    state.materialLocs.push_back(FileLoc{"(built in)", 0, 0});
    RAYFARM_RETURN_IF_ERROR(FileParser::ParseFileText(state, text, name));
    return std::move(state.scene);
}

Expected<Scene> ParseSdlFile(const std::string& path, FileSource& files) {
    const std::string resolved = files.Resolve("", path);
    Expected<std::string> text = files.Read(resolved);
    if (!text) return text.status();
    return ParseSdlText(*text, resolved, files);
}

}  // namespace rayfarm::scene
