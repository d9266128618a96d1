#pragma once

// The SDL parser's inside, shared by the files that define it one concept each:
//   sdl_parser.cpp          the entry points, statements, scene-wide singletons
//   sdl_block_reader.cpp    tokens into blocks of parameters and their values
//   sdl_camera_block.cpp    camera
//   sdl_image_block.cpp     image: the render settings a scene may carry
//   sdl_material_block.cpp  materials and their textures; material references
//   sdl_light_blocks.cpp    lights, and override (adjusts lights and materials so far)
//   sdl_shape_blocks.cpp    sphere, plane, triangle, cone
//   sdl_mesh_block.cpp      mesh: an OBJ file and its transform
//   sdl_include.cpp         include (SDL or NFF) and the other files a scene names

#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "common/scene/file_source.h"
#include "common/scene/scene.h"
#include "common/scene/sdl_params.h"
#include "common/scene/sdl_tokenizer.h"
#include "common/util/status.h"

namespace rayfarm::scene::sdl {

// The words that begin a statement; IsTopLevelKeyword says whether `word` is one.
const std::vector<std::string>& TopLevelKeywords();
bool IsTopLevelKeyword(const std::string& word);

// Shared state across the files of one scene.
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

// Parses the statements of one file into the shared ParseState.
class FileParser {
public:
    // Tokenizes and parses one file into `state`; used for the top-level file and every
    // include, with the include stack tracking the chain for cycle detection.
    static Status ParseFileText(ParseState& state, const std::string& text,
                                const std::string& name);

private:
    FileParser(ParseState& state, std::vector<Token> tokens, std::string name)
        : state_(state), tokens_(std::move(tokens)), name_(std::move(name)) {}

    // --- statements and singletons (sdl_parser.cpp) ---
    Status Run();
    Status ParseStatement();
    // camera, image, background and ambient describe the whole scene: a second one is
    // almost certainly a mistake (an include repeating the camera, say), so say where the
    // first one is rather than silently letting one win.
    Status ClaimSingleton(const Token& keyword);
    Status ParseTopLevelColor(const Token& keyword, Vec3d& out);

    // --- tokens, blocks and values (sdl_block_reader.cpp) ---
    const Token& Peek() const { return tokens_[pos_]; }
    const Token& Next() {
        const Token& token = tokens_[pos_];
        if (token.kind != TokenKind::kEnd) ++pos_;
        return token;
    }
    static Status Unexpected(const Token& got, const std::string& what);
    // A number token; `what` names it for the message. `nan` and `inf` are names to the
    // tokenizer, so they are caught here with a message that says why they do not count.
    Status ReadNumber(const std::string& what, Token& out);
    // `{ name value ... }` after `keyword`: every name one of `specs`, none twice, the
    // required ones all there.
    Status ParseBlock(const Token& keyword, std::span<const ParamSpec> specs, Params& out);
    Status ParseValue(const ParamSpec& spec, ParamValue& value);

    // --- one file per block ---
    Status ParseCamera(const Token& keyword);
    Status ParseImage(const Token& keyword);
    Status ParseMaterial(const Token& keyword);
    Status ParseTexture(const ParamValue& file, const Params& params, TextureRef& ref);
    Status LookUpMaterial(const Params& params, uint32_t& out);
    Status ParseLight(const Token& keyword);
    Status ParseOverride(const Token& keyword);
    Status ParseSphere(const Token& keyword);
    Status ParsePlane(const Token& keyword);
    Status ParseTriangle(const Token& keyword);
    Status ParseCone(const Token& keyword);
    Status ParseMesh(const Token& keyword);

    // --- includes and assets (sdl_include.cpp) ---
    Status ParseInclude(const Token& keyword);
    Status MergeNff(const Token& keyword, const std::string& text, const std::string& resolved);
    // Resolves and reads a file named in the scene. Textures are only checked here (the
    // renderer decodes them), and read once however many materials share them.
    Status ReadAsset(const ParamValue& v, const std::string& kind, std::string& resolved,
                     std::string* bytes);

    ParseState& state_;
    std::vector<Token> tokens_;
    std::string name_;
    size_t pos_ = 0;
};

}  // namespace rayfarm::scene::sdl
