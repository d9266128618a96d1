#pragma once

// How image.cpp finds the OpenImageIO module (common/image/oiio/oiio_module.h). Internal to
// common/image: callers use image.h, which loads the module on its first read or write.

#include <string>

#include "common/image/oiio/oiio_module.h"
#include "common/util/status.h"

namespace rayfarm::image {

// The module's file name. The build puts it into build/lib/ and gives every executable the
// RUNPATH $ORIGIN/../lib, so a bin/ folder beside a lib/ folder works from the build tree and
// once installed (bin/ and lib/ of a prefix such as /usr/local).
inline constexpr char kImageModuleFile[] = "librayfarm_image_oiio.so";
// When set (and not empty), the module's path instead: for installations that keep it
// elsewhere, and for tests.
inline constexpr char kImageModuleVariable[] = "RAYFARM_IMAGE_MODULE";

// Loads the module at `path` (a bare file name is searched like dlopen searches it, a path
// with a slash is taken as it is) and returns its function table. Each call loads afresh; the
// module is never unloaded. Errors (no such file, an unloadable file, no entry point, another
// interface version) name the path and carry dlerror()'s reason.
Expected<const RayfarmImageApi*> LoadImageModule(const std::string& path);

// The module of this process, loaded by the first call (thread-safe) from
// kImageModuleVariable or else kImageModuleFile; later calls return the same outcome, failures
// included, so a missing module costs one failed dlopen, not one per image.
const Expected<const RayfarmImageApi*>& ImageModule();

}  // namespace rayfarm::image
