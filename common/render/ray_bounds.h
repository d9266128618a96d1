#pragma once

#include <cstddef>
#include <cstdint>

#include "common/render/settings.h"
#include "common/render/tile.h"

namespace rayfarm::render {

// A shadow ray walks through at most this many see-through surfaces before the light counts
// as blocked; each crossing is counted as one more shadow ray (integrator.cpp).
inline constexpr int kMaxShadowCrossings = 64;

// The most rays of each kind one camera ray can lead to, by the integrator's structure, so a
// tile result claiming more is known to be forged. A camera ray shades at most a full binary
// tree of depth maxDepth (each shade below maxDepth spawns at most one reflection and one
// refraction ray); each shade fires, per light, at most max(1, lightSamples) shadow rays, each
// counted once plus once per crossing. Saturates at UINT64_MAX for deep trees. `camera` is 1
// when maxDepth >= 1 (SamplePixel traces no eye ray otherwise), else 0 and so is the rest.
RayCounts MostRaysPerCameraRay(const RenderSettings& settings, size_t lightCount);

// Products that saturate at UINT64_MAX instead of wrapping.
uint64_t SaturatingMultiply(uint64_t a, uint64_t b);

}  // namespace rayfarm::render
