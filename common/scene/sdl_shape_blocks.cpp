#include <array>
#include <cmath>

#include "common/scene/sdl_file_parser.h"

namespace rayfarm::scene::sdl {
namespace {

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

constexpr std::array kConeParams{
    ParamSpec{"base", ParamType::kNumbers, 3, true},
    ParamSpec{"base_radius", ParamType::kNumbers, 1, true},
    ParamSpec{"apex", ParamType::kNumbers, 3, true},
    ParamSpec{"apex_radius", ParamType::kNumbers, 1, true},
    ParamSpec{"material", ParamType::kName},
};

}  // namespace

Status FileParser::ParseSphere(const Token& keyword) {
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

Status FileParser::ParsePlane(const Token& keyword) {
    Params params;
    RAYFARM_RETURN_IF_ERROR(ParseBlock(keyword, kPlaneParams, params));
    Plane plane;
    plane.point = params.Required("point").vec3();
    RAYFARM_RETURN_IF_ERROR(CheckNonZeroVector(params.Required("normal"), "normal", plane.normal));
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

Status FileParser::ParseTriangle(const Token& keyword) {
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

Status FileParser::ParseCone(const Token& keyword) {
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

}  // namespace rayfarm::scene::sdl
