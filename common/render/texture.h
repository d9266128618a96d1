#pragma once

#include <string>
#include <vector>

#include "common/geometry/vec.h"
#include "common/scene/scene.h"
#include "common/util/huge_page_allocator.h"
#include "common/util/status.h"

namespace rayfarm::render {

// An image texture in linear float RGB, looked up with bilinear filtering.
class Texture {
public:
    // Decodes image file bytes (any format OpenImageIO reads). 8-bit sRGB-encoded images are
    // converted to linear. `name` is used in error messages.
    static Expected<Texture> Decode(const std::string& bytes, const std::string& name);
    static Texture FromTexels(int width, int height, util::LargeVector<Color> texels);

    // Bilinear lookup; texel centres sit at ((i + 0.5) / width, (j + 0.5) / height), v = 0 is
    // the top row. Repeat wraps uv, clamp holds the edge texels. Finite for any finite uv.
    Color Lookup(Vec2 uv, scene::TextureWrap wrap) const;

    int width() const { return width_; }
    int height() const { return height_; }

private:
    int width_ = 0;
    int height_ = 0;
    util::LargeVector<Color> texels_;  // row-major, top row first
};

}  // namespace rayfarm::render
