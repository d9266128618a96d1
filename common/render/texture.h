#pragma once

#include "common/geometry/vec.h"
#include "common/util/huge_page_allocator.h"

namespace rayfarm::render {

// What a lookup does beyond [0, 1): repeat the texture, or hold its edge texels.
enum class TextureWrap { kRepeat, kClamp };

// An image texture in linear float RGB, looked up with bilinear filtering. The tracer never
// decodes files: the world's builder (scene/build_world.h) decodes them and hands the texels in.
class Texture {
public:
    // Takes decoded linear texels, row-major, top row first; width * height of them (CHECK).
    // Non-finite texels become black, so that every lookup stays finite.
    static Texture FromTexels(int width, int height, util::LargeVector<Color> texels);

    // Bilinear lookup; texel centres sit at ((i + 0.5) / width, (j + 0.5) / height), v = 0 is
    // the top row. Repeat wraps uv, clamp holds the edge texels. Finite for any finite uv.
    Color Lookup(Vec2 uv, TextureWrap wrap) const;

    int width() const { return width_; }
    int height() const { return height_; }

private:
    int width_ = 0;
    int height_ = 0;
    util::LargeVector<Color> texels_;  // row-major, top row first
};

}  // namespace rayfarm::render
