// libFuzzer target: arbitrary bytes as a Wavefront OBJ mesh. The first byte picks how the mesh
// is placed and shaded, so every normals mode and the mirroring transform (which reverses the
// winding) are reached; the rest is the file.
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/scene/obj_loader.h"
#include "tests/fuzz/scene_invariants.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size == 0) return 0;
    using rayfarm::scene::MeshNormals;
    const uint8_t choice = data[0];
    const MeshNormals kModes[] = {MeshNormals::kFromFile, MeshNormals::kSmooth, MeshNormals::kFlat};
    const MeshNormals normals = kModes[(choice & 3) % 3];
    rayfarm::scene::MeshTransform transform;
    if (choice & 4) transform.scale = {-1, 2, 0.5};  // mirrors
    if (choice & 8) transform.rotateDegrees = {30, 45, 90};
    if (choice & 16) transform.translate = {1e3, -2, 0.25};

    const std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
    auto mesh = rayfarm::scene::LoadObjMesh(bytes, "mesh.obj", transform, normals);
    // An error is fine; a mesh must have triangles, indices in range and finite numbers.
    if (!mesh.ok()) return 0;
    rayfarm::fuzz::RequireValidMesh(*mesh);
    rayfarm::fuzz::Require(!mesh->indices.empty(), "a loaded mesh has triangles");
    return 0;
}
