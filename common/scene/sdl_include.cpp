#include "common/scene/load_scene.h"
#include "common/scene/nff_parser.h"
#include "common/scene/sdl_file_parser.h"

namespace rayfarm::scene::sdl {
namespace {

constexpr size_t kMaxIncludeDepth = 32;

}  // namespace

Status FileParser::ParseInclude(const Token& keyword) {
    const Token& path = Next();
    if (path.kind != TokenKind::kString) return Unexpected(path, "a quoted file name to include");
    const std::string resolved = state_.files.Resolve(name_, path.text);
    auto& stack = state_.includeStack;
    for (size_t i = 0; i < stack.size(); ++i) {
        if (stack[i] != resolved) continue;
        std::string chain;
        for (size_t j = i; j < stack.size(); ++j) chain += stack[j] + " -> ";
        return ErrorAt(path.loc, "include cycle: " + chain + resolved);
    }
    if (stack.size() >= kMaxIncludeDepth) {
        return ErrorAt(keyword.loc,
                       "includes nest deeper than " + std::to_string(kMaxIncludeDepth) + " files");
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
Status FileParser::MergeNff(const Token& keyword, const std::string& text,
                            const std::string& resolved) {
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

Status FileParser::ReadAsset(const ParamValue& v, const std::string& kind, std::string& resolved,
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

}  // namespace rayfarm::scene::sdl
