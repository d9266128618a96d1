#include "common/scene/obj_loader.h"

#include <tiny_obj_loader.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <unordered_map>

namespace rayfarm::scene {
namespace {

// Drops `mtllib` requests: materials come from the SDL, and a farm worker has no files
// beyond the scene bundle to read them from anyway.
class IgnoreMaterials : public tinyobj::MaterialReader {
public:
    bool operator()(const std::string& /*matId*/, std::vector<tinyobj::material_t>* /*materials*/,
                    std::map<std::string, int>* /*matMap*/, std::string* /*warn*/,
                    std::string* /*err*/) override {
        return true;
    }
};

Vec3d RotateAxis(Vec3d v, int axis, double degrees) {
    if (degrees == 0) return v;
    const double radians = degrees * (std::numbers::pi / 180.0);
    const double c = std::cos(radians);
    const double s = std::sin(radians);
    // Right-handed rotation about one axis; the other two coordinates turn in their plane.
    const int i = (axis + 1) % 3;
    const int j = (axis + 2) % 3;
    Vec3d out = v;
    out[i] = c * v[i] - s * v[j];
    out[j] = s * v[i] + c * v[j];
    return out;
}

Vec3d Rotate(Vec3d v, const Vec3d& degrees) {
    v = RotateAxis(v, 0, degrees.x);
    v = RotateAxis(v, 1, degrees.y);
    return RotateAxis(v, 2, degrees.z);
}

bool IsFinite(const Vec3d& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

struct CornerKey {
    int position;
    int normal;
    int uv;
    bool operator==(const CornerKey&) const = default;
};

struct CornerKeyHash {
    size_t operator()(const CornerKey& k) const {
        size_t h = std::hash<int>()(k.position);
        h = h * 1000003u ^ std::hash<int>()(k.normal);
        return h * 1000003u ^ std::hash<int>()(k.uv);
    }
};

Status Fail(const std::string& name, const std::string& problem) {
    return Status::Error(name + ": " + problem);
}

// Trims tinyobjloader's multi-line messages to one readable line.
std::string OneLine(std::string text) {
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
    for (char& c : text) {
        if (c == '\n') c = ' ';
    }
    return text;
}

// What the faces of an OBJ file carry, counted over every corner.
struct CornerCounts {
    size_t corners = 0;
    size_t withNormal = 0;
    size_t withUv = 0;
};

// The file's contents, each attribute's count in OBJ terms.
struct ObjData {
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    int positionCount = 0;
    int normalCount = 0;
    int uvCount = 0;
};

Status ReadObj(const std::string& bytes, const std::string& name, ObjData& obj) {
    std::vector<tinyobj::material_t> materials;
    std::string warn;
    std::string err;
    std::istringstream in(bytes);
    IgnoreMaterials ignoreMaterials;
    if (!tinyobj::LoadObj(&obj.attrib, &obj.shapes, &materials, &warn, &err, &in, &ignoreMaterials,
                          /*triangulate=*/true)) {
        return Fail(name, err.empty() ? "not a valid OBJ file" : OneLine(err));
    }
    obj.positionCount = static_cast<int>(obj.attrib.vertices.size() / 3);
    obj.normalCount = static_cast<int>(obj.attrib.normals.size() / 3);
    obj.uvCount = static_cast<int>(obj.attrib.texcoords.size() / 2);
    return Status::Ok();
}

// One pass over every corner: each index in range, and each attribute on every corner or none.
Status CountCorners(const ObjData& obj, const std::string& name, CornerCounts& counts) {
    for (const tinyobj::shape_t& shape : obj.shapes) {
        for (const tinyobj::index_t& index : shape.mesh.indices) {
            ++counts.corners;
            if (index.vertex_index < 0 || index.vertex_index >= obj.positionCount) {
                return Fail(name, "face refers to vertex " +
                                      std::to_string(index.vertex_index + 1) + " of " +
                                      std::to_string(obj.positionCount));
            }
            if (index.normal_index >= obj.normalCount) {
                return Fail(name, "face refers to normal " +
                                      std::to_string(index.normal_index + 1) + " of " +
                                      std::to_string(obj.normalCount));
            }
            if (index.texcoord_index >= obj.uvCount) {
                return Fail(name, "face refers to uv " + std::to_string(index.texcoord_index + 1) +
                                      " of " + std::to_string(obj.uvCount));
            }
            if (index.normal_index >= 0) ++counts.withNormal;
            if (index.texcoord_index >= 0) ++counts.withUv;
        }
    }
    if (counts.corners == 0) return Fail(name, "no triangles (an OBJ mesh needs 'f' lines)");
    if (counts.corners % 3 != 0) return Fail(name, "faces could not be triangulated");
    if (counts.withNormal != 0 && counts.withNormal != counts.corners) {
        return Fail(name, "some face corners have normals and others do not");
    }
    if (counts.withUv != 0 && counts.withUv != counts.corners) {
        return Fail(name, "some face corners have uvs and others do not");
    }
    return Status::Ok();
}

// Turns OBJ corners into the mesh's vertices and triangles in world space: one vertex per
// distinct (position, normal, uv) used, so uv seams and hard edges split vertices and nothing
// else does. `positionOfVertex` gets each vertex's OBJ position, for smoothing.
class VertexBuilder {
public:
    VertexBuilder(const ObjData& obj, const std::string& name, const MeshTransform& transform,
                  bool useFileNormals, bool useUvs)
        : obj_(obj),
          name_(name),
          transform_(transform),
          useFileNormals_(useFileNormals),
          useUvs_(useUvs) {}

    Status Build(size_t cornerCount, Mesh& mesh, std::vector<int>& positionOfVertex) {
        mesh.indices.reserve(cornerCount);
        for (const tinyobj::shape_t& shape : obj_.shapes) {
            for (const tinyobj::index_t& index : shape.mesh.indices) {
                const CornerKey key{index.vertex_index, useFileNormals_ ? index.normal_index : -1,
                                    useUvs_ ? index.texcoord_index : -1};
                auto [it, inserted] = vertexOf_.try_emplace(key, 0);
                if (inserted) {
                    it->second = static_cast<uint32_t>(mesh.positions.size());
                    RAYFARM_RETURN_IF_ERROR(AddVertex(key, mesh));
                    positionOfVertex.push_back(key.position);
                }
                mesh.indices.push_back(it->second);
            }
        }
        return Status::Ok();
    }

private:
    // Normals transform by the inverse transpose of the linear part R*S, which is R*S^-1 as
    // R is orthogonal (e.g. pbrt-v4 Transform::ApplyInverse on normals).
    Vec3d ToWorldPoint(Vec3d p) const {
        return Rotate(p * transform_.scale, transform_.rotateDegrees) + transform_.translate;
    }
    Vec3d ToWorldNormal(Vec3d n) const {
        return glm::normalize(Rotate(n / transform_.scale, transform_.rotateDegrees));
    }

    Status AddVertex(const CornerKey& key, Mesh& mesh) const {
        const std::vector<tinyobj::real_t>& positions = obj_.attrib.vertices;
        const size_t p = static_cast<size_t>(key.position) * 3;
        mesh.positions.push_back(
            ToWorldPoint(Vec3d{positions[p], positions[p + 1], positions[p + 2]}));
        if (!IsFinite(mesh.positions.back())) {
            return Fail(name_, "vertex " + std::to_string(key.position + 1) +
                                   " is not finite after the transform");
        }
        if (useFileNormals_) {
            const std::vector<tinyobj::real_t>& normals = obj_.attrib.normals;
            const size_t n = static_cast<size_t>(key.normal) * 3;
            const Vec3d normal{normals[n], normals[n + 1], normals[n + 2]};
            if (!IsFinite(normal) || glm::length(normal) == 0) {
                return Fail(name_, "normal " + std::to_string(key.normal + 1) +
                                       " is zero or not finite (write 'smooth true' or "
                                       "'smooth false' in the mesh to ignore the file's "
                                       "normals)");
            }
            mesh.normals.push_back(ToWorldNormal(normal));
        }
        if (useUvs_) {
            const size_t t = static_cast<size_t>(key.uv) * 2;
            const Vec2d uv{obj_.attrib.texcoords[t], 1.0 - obj_.attrib.texcoords[t + 1]};
            if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) {
                return Fail(name_, "uv " + std::to_string(key.uv + 1) + " is not finite");
            }
            mesh.uvs.push_back(uv);
        }
        return Status::Ok();
    }

    const ObjData& obj_;
    const std::string& name_;
    const MeshTransform& transform_;
    const bool useFileNormals_;
    const bool useUvs_;
    std::unordered_map<CornerKey, uint32_t, CornerKeyHash> vertexOf_;
};

// A mirroring transform turns counter-clockwise faces clockwise; swap two corners so the
// geometric normal still agrees with the (transformed) shading normals.
void KeepWindingThroughMirror(const MeshTransform& transform, Mesh& mesh) {
    const double determinant = transform.scale.x * transform.scale.y * transform.scale.z;
    if (determinant >= 0) return;
    for (size_t i = 0; i < mesh.indices.size(); i += 3) {
        std::swap(mesh.indices[i + 1], mesh.indices[i + 2]);
    }
}

// Summing unnormalised cross products weights each face by its area, the common choice (Max,
// "Weights for computing vertex normals from facet normals", 1999, lists the alternatives).
// Vertices split by uv seams share their position's normal.
void SmoothNormals(int positionCount, const std::vector<int>& positionOfVertex, Mesh& mesh) {
    std::vector<Vec3d> sum(static_cast<size_t>(positionCount), Vec3d(0));
    for (size_t i = 0; i < mesh.indices.size(); i += 3) {
        const Vec3d& a = mesh.positions[mesh.indices[i]];
        const Vec3d& b = mesh.positions[mesh.indices[i + 1]];
        const Vec3d& c = mesh.positions[mesh.indices[i + 2]];
        const Vec3d faceNormal = glm::cross(b - a, c - a);
        for (size_t k = 0; k < 3; ++k) {
            sum[static_cast<size_t>(positionOfVertex[mesh.indices[i + k]])] += faceNormal;
        }
    }
    mesh.normals.reserve(mesh.positions.size());
    for (int position : positionOfVertex) {
        const Vec3d& s = sum[static_cast<size_t>(position)];
        const double length = glm::length(s);
        // Only vertices of degenerate faces alone sum to zero; nothing hits those faces.
        mesh.normals.push_back(length > 0 ? s / length : Vec3d(0, 0, 1));
    }
}

}  // namespace

Expected<Mesh> LoadObjMesh(const std::string& bytes, const std::string& name,
                           const MeshTransform& transform, MeshNormals normals) {
    if (transform.scale.x == 0 || transform.scale.y == 0 || transform.scale.z == 0) {
        return Fail(name, "mesh scale has a zero component");
    }
    ObjData obj;
    RAYFARM_RETURN_IF_ERROR(ReadObj(bytes, name, obj));
    CornerCounts counts;
    RAYFARM_RETURN_IF_ERROR(CountCorners(obj, name, counts));
    const bool useFileNormals = normals == MeshNormals::kFromFile && counts.withNormal != 0;
    const bool useUvs = counts.withUv != 0;

    Mesh mesh;
    mesh.name = name;
    std::vector<int> positionOfVertex;  // OBJ position index of each new vertex
    VertexBuilder vertices(obj, name, transform, useFileNormals, useUvs);
    RAYFARM_RETURN_IF_ERROR(vertices.Build(counts.corners, mesh, positionOfVertex));
    KeepWindingThroughMirror(transform, mesh);
    if (normals == MeshNormals::kSmooth) SmoothNormals(obj.positionCount, positionOfVertex, mesh);
    return mesh;
}

}  // namespace rayfarm::scene
