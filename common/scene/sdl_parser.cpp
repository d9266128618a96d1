#include "common/scene/sdl_parser.h"

#include <algorithm>

#include "common/scene/file_loc.h"
#include "common/scene/sdl_file_parser.h"
#include "common/scene/suggest.h"

namespace rayfarm::scene {
namespace sdl {

const std::vector<std::string>& TopLevelKeywords() {
    static const std::vector<std::string> kKeywords{
        "include", "camera", "image",    "background", "ambient", "material", "light",
        "sphere",  "plane",  "triangle", "mesh",       "cone",    "override"};
    return kKeywords;
}

bool IsTopLevelKeyword(const std::string& word) {
    const std::vector<std::string>& keywords = TopLevelKeywords();
    return std::find(keywords.begin(), keywords.end(), word) != keywords.end();
}

Status FileParser::ParseFileText(ParseState& state, const std::string& text,
                                 const std::string& name) {
    Expected<std::vector<Token>> tokens = TokenizeSdl(text, name);
    if (!tokens) return tokens.status();
    state.includeStack.push_back(name);
    Status status = FileParser(state, std::move(*tokens), name).Run();
    state.includeStack.pop_back();
    return status;
}

Status FileParser::Run() {
    while (Peek().kind != TokenKind::kEnd) RAYFARM_RETURN_IF_ERROR(ParseStatement());
    return Status::Ok();
}

Status FileParser::ParseStatement() {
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
    return ErrorAt(keyword.loc, "unknown keyword '" + k + "'" + DidYouMean(k, TopLevelKeywords()));
}

Status FileParser::ClaimSingleton(const Token& keyword) {
    auto [it, inserted] = state_.singletons.try_emplace(keyword.text, keyword.loc);
    if (inserted) return Status::Ok();
    return ErrorAt(keyword.loc,
                   "'" + keyword.text + "' given twice (first at " + LocText(it->second) + ")");
}

Status FileParser::ParseTopLevelColor(const Token& keyword, Vec3d& out) {
    RAYFARM_RETURN_IF_ERROR(ClaimSingleton(keyword));
    ParamValue value;
    value.keyLoc = keyword.loc;
    RAYFARM_RETURN_IF_ERROR(
        ParseValue(ParamSpec{keyword.text.c_str(), ParamType::kNumbers, 3}, value));
    RAYFARM_RETURN_IF_ERROR(CheckAtLeast(&value, keyword.text, 0));
    out = value.vec3();
    return Status::Ok();
}

}  // namespace sdl

Expected<Scene> ParseSdlText(const std::string& text, const std::string& name, FileSource& files) {
    sdl::ParseState state(files);
    state.scene.sourceName = name;
    Material builtIn;
    builtIn.name = "default";
    state.scene.materials.push_back(builtIn);
    state.materialIndex.emplace("default", 0);
    state.materialNames.push_back("default");
    state.materialLocs.push_back(FileLoc{"(built in)", 0, 0});
    RAYFARM_RETURN_IF_ERROR(sdl::FileParser::ParseFileText(state, text, name));
    return std::move(state.scene);
}

Expected<Scene> ParseSdlFile(const std::string& path, FileSource& files) {
    const std::string resolved = files.Resolve("", path);
    Expected<std::string> text = files.Read(resolved);
    if (!text) return text.status();
    return ParseSdlText(*text, resolved, files);
}

}  // namespace rayfarm::scene
