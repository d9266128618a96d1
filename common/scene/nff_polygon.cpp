#include "common/scene/nff_polygon.h"

#include <cmath>
#include <limits>
#include <utility>

#include "common/scene/polygon_triangulation.h"

namespace rayfarm::scene {
namespace {

constexpr uint32_t kUnmapped = std::numeric_limits<uint32_t>::max();

// A given shading normal, unit length, on the side of `geometric`; `geometric` itself when
// the given one is zero or not finite.
Vec3d ShadingNormal(const Vec3d& given, const Vec3d& geometric) {
    const double length = glm::length(given);
    if (!(length > 0) || !std::isfinite(length)) return geometric;
    const Vec3d n = given / length;
    if (!std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z)) return geometric;
    return glm::dot(n, geometric) < 0 ? -n : n;
}

}  // namespace

int NffPolygon::Triangulate(std::span<const Vec3d> positions, std::span<const Vec3d> normals,
                            bool smooth) {
    positions_ = positions;
    normals_ = normals;
    smooth_ = smooth;
    reverse_ = false;
    geometric_ = Vec3d(0.0);
    triangles_.clear();
    const int count = TriangulatePolygon(positions_, triangles_);
    if (count == 0 || !smooth) return count;
    // Shading normals are made to agree with the geometric one. The winding follows the
    // majority of the given normals (SPD's patches agree with their winding; a few degenerate
    // rim patches of the teapot at low resolution do not), and a normal on the wrong side is
    // flipped; a zero or non-finite normal becomes the geometric one.
    geometric_ = glm::normalize(PolygonNormal(positions_));
    double agreement = 0;
    for (const Vec3d& n : normals_) {
        const double length = glm::length(n);
        if (length > 0 && std::isfinite(length)) agreement += glm::dot(n, geometric_) / length;
    }
    if (agreement < 0) {
        reverse_ = true;
        geometric_ = -geometric_;
    }
    return count;
}

void NffPolygon::AppendTo(Mesh& mesh) {
    remap_.assign(positions_.size(), kUnmapped);
    for (size_t t = 0; t < triangles_.size(); t += 3) {
        uint32_t corners[3] = {triangles_[t], triangles_[t + 1], triangles_[t + 2]};
        if (reverse_) std::swap(corners[1], corners[2]);
        for (uint32_t local : corners) {
            if (remap_[local] == kUnmapped) {
                remap_[local] = uint32_t(mesh.positions.size());
                mesh.positions.push_back(positions_[local]);
                if (smooth_) mesh.normals.push_back(ShadingNormal(normals_[local], geometric_));
            }
            mesh.indices.push_back(remap_[local]);
        }
    }
}

}  // namespace rayfarm::scene
