#pragma once

#include <ostream>

#include "common/scene/scene.h"

namespace rayfarm::scene {

// Writes `scene` as one self-contained SDL file (syntax: the
// scenes/README.md reference) such that ParseSdlText of the output gives the same scene:
// every number is written in the shortest form that reads back to the same double, every
// material parameter explicitly, image settings only where the scene has them.
//
// What reading back does not preserve exactly: mesh triangles are written as `triangle`
// blocks (one-triangle meshes when read back: same triangles, materials and normals, not
// the same grouping); the parser adds its built-in material `default` first, so material
// indices shift while names stay; shading normals and a plane's u axis are renormalised
// by the parser (a rounding-level change). A material the SDL cannot name (not an
// identifier, a duplicate, or `default` with non-default values) is written under a
// generated name `m<index>`. Texture paths are written as stored, so the output must live
// where they resolve (rayfarm convert rewrites them relative to the file it writes). The caller
// checks the stream's state for write errors.
void WriteSdl(const Scene& scene, std::ostream& out);

}  // namespace rayfarm::scene
