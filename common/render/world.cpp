#include "common/render/world.h"

namespace rayfarm::render {

GeometryStats WorldGeometryStats(const World& world) {
    GeometryStats stats = world.geometry.Stats();
    const GeometryStats glass = world.seeThrough.Stats();
    stats.seeThroughPrimitives = glass.primitives + glass.planes;
    stats.bvhBytes += glass.bvhBytes;
    stats.buildSeconds += glass.buildSeconds;
    return stats;
}

}  // namespace rayfarm::render
