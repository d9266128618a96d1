#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>

#include "common/geometry/vec.h"

namespace rayfarm::render {

// Moves a ray origin off the surface at `p` with geometric normal `n`, to the side `direction`
// points to, by an amount that scales with the magnitude of p's coordinates (integer ULP
// steps), so it works at any scene scale. Inline, because every shadow, mirror and refraction
// ray starts here: out of line it was 4% of SPD mount's profile (bench/NOTES.md, change 32).
//
// After Wächter and Binder, "A Fast and Robust Method for Avoiding Self-Intersection" (Ray
// Tracing Gems, ch. 6). A computed hit point is off the true surface by a few ulps of its
// coordinates, so each coordinate moves by a number of ulps proportional to the normal's
// component: stepping the bit pattern of a float by k moves it k ulps, at any magnitude.
// A coordinate close to 0 has ulps far finer than the error of the point (which comes from
// its larger coordinates), so it moves by a fixed fraction of the point's size instead.
//
// Their constants (1/32 for "close to 0", 1/65536 for that fraction) assume a scene of about
// unit size. We scale both by the point's largest coordinate, which gives exactly their method
// for a point of magnitude 1 and makes it scale-free: a 1e-4 scene gets offsets 1e-4 times as
// large, instead of 1.5e-5 (a sizeable fraction of every object in it).
inline Vec3 OffsetRayOrigin(const Vec3& p, const Vec3& n, const Vec3& direction) {
    constexpr float kIntScale = 256.0f;           // ulps per unit of normal
    constexpr float kOriginFraction = 1.0f / 32;  // "close to 0", relative to the point's size
    constexpr float kFloatScale = 1.0f / 65536;   // the step there, relative to the point's size
    // A point at the render-space origin (the eye) has no size of its own; below this size the
    // step stops shrinking. It is far below any scene scale we support (1e-4).
    constexpr float kMinSize = 1.0f / 65536;

    const Vec3 out = glm::dot(n, direction) < 0.0f ? -n : n;
    const Vec3 magnitude = glm::abs(p);
    const float size = std::max({magnitude.x, magnitude.y, magnitude.z, kMinSize});
    const float nearZero = size * kOriginFraction;
    const float smallStep = size * kFloatScale;

    Vec3 result;
    for (int i = 0; i < 3; ++i) {
        if (magnitude[i] < nearZero) {
            result[i] = p[i] + smallStep * out[i];
            continue;
        }
        // Adding to the bits moves away from zero for either sign, so a negative coordinate
        // moves towards +n by subtracting. Unsigned arithmetic: the wrap is defined, and away
        // from 0 and infinity it never happens.
        const auto steps = uint32_t(int32_t(kIntScale * out[i]));
        const uint32_t bits = std::bit_cast<uint32_t>(p[i]);
        result[i] = std::bit_cast<float>(p[i] < 0.0f ? bits - steps : bits + steps);
    }
    return result;
}

}  // namespace rayfarm::render
