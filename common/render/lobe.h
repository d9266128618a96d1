#pragma once

#include <cmath>

#include "common/geometry/constants.h"
#include "common/geometry/frame.h"
#include "common/geometry/vec.h"

namespace rayfarm::render {

// Perturbs a unit direction `axis` by importance-sampling a Phong-like lobe cos^e around it,
// with e = 2 / width^2: for narrow lobes the angle from the axis is then Rayleigh distributed
// with an RMS of `width` radians. `u` is a stratified point of [0, 1)^2. The inverse CDF of
// the cos^e lobe is cos(theta) = u^(1 / (e + 1)) (Phong sampling, as in Lafortune and
// Willems 1994).
inline Vec3 SampleLobe(const Vec3& axis, float width, Vec2 u) {
    const float exponent = 2.0f / (width * width);
    const float cosTheta = std::pow(1.0f - u.x, 1.0f / (exponent + 1.0f));  // 1 - u.x in (0, 1]
    const float sinTheta = std::sqrt(std::max(0.0f, 1.0f - cosTheta * cosTheta));
    const float phi = kTwoPi * u.y;
    const Frame frame = Frame::FromAxis(axis);
    return glm::normalize(
        frame.ToWorld(Vec3(sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta)));
}

// A direction that went to the wrong side of a surface (normal `n` marks the right side) is
// mirrored back across the tangent plane: deterministic, and keeps the lobe's energy.
inline Vec3 KeepOnSide(const Vec3& direction, const Vec3& n, bool wantPositive) {
    const float d = glm::dot(direction, n);
    if ((d > 0.0f) == wantPositive && d != 0.0f) return direction;
    Vec3 mirrored = direction - 2.0f * d * n;
    if (glm::dot(mirrored, n) == 0.0f) mirrored += (wantPositive ? 1e-3f : -1e-3f) * n;
    return glm::normalize(mirrored);
}

}  // namespace rayfarm::render
