#include <array>

#include "common/scene/obj_loader.h"
#include "common/scene/sdl_file_parser.h"

namespace rayfarm::scene::sdl {
namespace {

constexpr std::array kMeshParams{
    ParamSpec{"file", ParamType::kString, 1, true}, ParamSpec{"scale", ParamType::kOneOrThree},
    ParamSpec{"rotate", ParamType::kNumbers, 3},    ParamSpec{"translate", ParamType::kNumbers, 3},
    ParamSpec{"smooth", ParamType::kBool},          ParamSpec{"material", ParamType::kName},
};

}  // namespace

Status FileParser::ParseMesh(const Token& keyword) {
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

}  // namespace rayfarm::scene::sdl
