#include "common/render/ray_bounds.h"

#include <algorithm>
#include <limits>

namespace rayfarm::render {

uint64_t SaturatingMultiply(uint64_t a, uint64_t b) {
    uint64_t product = 0;
    if (__builtin_mul_overflow(a, b, &product)) return std::numeric_limits<uint64_t>::max();
    return product;
}

namespace {

// 2^k - 1: the nodes of a full binary tree of depth k, saturated.
uint64_t FullTreeNodes(int depth) {
    if (depth <= 0) return 0;
    if (depth >= 64) return std::numeric_limits<uint64_t>::max();
    return (uint64_t(1) << depth) - 1;
}

}  // namespace

RayCounts MostRaysPerCameraRay(const RenderSettings& settings, size_t lightCount) {
    RayCounts most;
    if (settings.maxDepth < 1) return most;
    most.camera = 1;
    // Shades at depths 1 .. maxDepth - 1 may spawn secondary rays; those at maxDepth do not.
    const uint64_t branching = FullTreeNodes(settings.maxDepth - 1);
    most.reflection = branching;
    most.refraction = branching;
    const uint64_t shades = FullTreeNodes(settings.maxDepth);
    const uint64_t perLight = uint64_t(std::max(1, settings.lightSamples));
    const uint64_t perShadowRay = 1 + uint64_t(kMaxShadowCrossings);
    most.shadow = SaturatingMultiply(
        SaturatingMultiply(shades, SaturatingMultiply(uint64_t(lightCount), perLight)),
        perShadowRay);
    return most;
}

}  // namespace rayfarm::render
