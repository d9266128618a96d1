#pragma once

#include <string>

#include "common/render/texture.h"
#include "common/render/world.h"
#include "common/scene/file_source.h"
#include "common/scene/scene.h"
#include "common/util/status.h"

namespace rayfarm::scene {

// Turns a parsed scene into something to trace: decodes its textures through `files`, moves it
// into render space (the eye at the origin, in double precision, then narrowed to float) and
// builds the BVH, as pbrt's scene code creates its primitives. The scene library knows the
// renderer; the renderer never knows the scene. Errors name the asset that failed.
Expected<render::World> BuildWorld(const Scene& scene, FileSource& files);

// Decodes image file bytes (any format OpenImageIO reads) into a texture; 8-bit sRGB-encoded
// images are converted to linear. Errors carry `name`.
Expected<render::Texture> DecodeTexture(const std::string& bytes, const std::string& name);

}  // namespace rayfarm::scene
