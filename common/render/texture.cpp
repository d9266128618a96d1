// Image textures: decoded once when the world is built, then looked up per shading point.
#include "common/render/texture.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "common/util/check.h"

namespace rayfarm::render {
namespace {

// Non-finite texels (an EXR may hold them) would make every lookup touching them non-finite;
// they become black so that lookups stay finite.
void ZeroNonFinite(util::LargeVector<Color>& texels) {
    for (Color& t : texels) {
        for (int c = 0; c < 3; ++c) {
            if (!std::isfinite(t[c])) t[c] = 0;
        }
    }
}

// The fractional part of `t` in [0, 1). Taken before scaling by the texture size: for
// |t| < 2^23, t - floor(t) is exact in float, and beyond that every float is an integer, so
// huge coordinates give 0 rather than a texel index that overflows. NaN and infinities (no
// meaningful phase) give 0.
float Wrap01(float t) {
    if (!std::isfinite(t)) return 0.0f;
    const float f = t - std::floor(t);
    // A tiny negative t gives 1 - tiny, which rounds to exactly 1.0f: the same point as 0.
    return f >= 1.0f ? 0.0f : f;
}

// Texel indices on either side of a coordinate and the weight of the second, along one axis
// of `size` texels.
struct Span {
    int i0;
    int i1;
    float t;
};

Span SpanFor(float coordinate, int size, TextureWrap wrap) {
    float unit;
    if (wrap == TextureWrap::kRepeat) {
        unit = Wrap01(coordinate);
    } else {
        // NaN fails both comparisons of clamp; make it 0 first. Infinities clamp to an edge.
        unit = std::isnan(coordinate) ? 0.0f : std::clamp(coordinate, 0.0f, 1.0f);
    }
    // Texel i covers [i, i + 1) in texel space, its centre at i + 0.5.
    const float x = unit * float(size) - 0.5f;
    const float x0 = std::floor(x);
    Span span;
    span.t = x - x0;
    // x lies in [-0.5, size - 0.5]; the clamp guards against rounding at the ends.
    const int i = std::clamp(static_cast<int>(x0), -1, size - 1);
    if (wrap == TextureWrap::kRepeat) {
        span.i0 = i < 0 ? size - 1 : i;
        span.i1 = i + 1 >= size ? 0 : i + 1;
    } else {
        span.i0 = std::max(i, 0);
        span.i1 = std::min(i + 1, size - 1);
    }
    return span;
}

// a + t (b - a) rather than (1 - t) a + t b: it gives a exactly when t = 0 or a == b, so texel
// centres, clamped edges and constant textures return their texel unchanged.
Color Lerp(const Color& a, const Color& b, float t) { return a + t * (b - a); }

}  // namespace

Texture Texture::FromTexels(int width, int height, util::LargeVector<Color> texels) {
    RAYFARM_CHECK(width > 0 && height > 0);
    RAYFARM_CHECK(texels.size() == size_t(width) * size_t(height));
    Texture texture;
    texture.width_ = width;
    texture.height_ = height;
    texture.texels_ = std::move(texels);
    ZeroNonFinite(texture.texels_);
    return texture;
}

Color Texture::Lookup(Vec2 uv, TextureWrap wrap) const {
    if (texels_.empty()) return Color(0.0f);  // a default-constructed texture is black
    const Span s = SpanFor(uv.x, width_, wrap);
    const Span r = SpanFor(uv.y, height_, wrap);  // v = 0 is the top row, row 0 in memory
    const size_t w = size_t(width_);
    const Color& c00 = texels_[size_t(r.i0) * w + size_t(s.i0)];
    const Color& c10 = texels_[size_t(r.i0) * w + size_t(s.i1)];
    const Color& c01 = texels_[size_t(r.i1) * w + size_t(s.i0)];
    const Color& c11 = texels_[size_t(r.i1) * w + size_t(s.i1)];
    return Lerp(Lerp(c00, c10, s.t), Lerp(c01, c11, s.t), r.t);
}

}  // namespace rayfarm::render
