#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/geometry/vec.h"
#include "common/scene/scene.h"

namespace rayfarm::scene {

// One NFF polygon (p) or polygonal patch (pp) on its way into a Mesh: ear-clipped into
// triangles, each corner stored once, and a patch's shading normals made to agree with its
// geometric normal so that no barycentric blend of them can vanish. One object serves every
// polygon of a file: its scratch is reused, so a 10,000-polygon file allocates a handful of
// times.
class NffPolygon {
public:
    // Triangulates the polygon `positions`; a patch (`smooth`) gives one shading normal per
    // corner in `normals`. Returns how many triangles it has, 0 when it has no area. Both
    // spans are read again by the AppendTo that follows, and must live until then.
    int Triangulate(std::span<const Vec3d> positions, std::span<const Vec3d> normals, bool smooth);
    // Appends the triangles of the polygon last triangulated to `mesh`.
    void AppendTo(Mesh& mesh);

private:
    std::span<const Vec3d> positions_, normals_;
    bool smooth_ = false;
    bool reverse_ = false;  // the winding disagrees with most given normals: flip it
    Vec3d geometric_{0.0};  // unit, on the side most given normals are (smooth only)
    std::vector<uint32_t> triangles_, remap_;
};

}  // namespace rayfarm::scene
