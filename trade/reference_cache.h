#pragma once

// The image every setting is compared with: rendered once with far more samples than any setting
// tried, and kept in the study's folder under a name that says exactly what it is of.

#include <string>
#include <vector>

#include "common/image/image.h"
#include "common/render/settings.h"
#include "common/render/world.h"
#include "common/util/status.h"

namespace rayfarm::trade {

// The reference's quality knobs.
struct ReferenceQuality {
    int samplesPerAxis = 16;
    int lightSamples = 16;
    int maxDepth = 16;
};

// `base` at the reference's quality, with a seed of its own: the reference must not share the
// noise of the settings it judges (they all use `base`'s seed).
render::RenderSettings ReferenceSettings(const render::RenderSettings& base,
                                         const ReferenceQuality& quality);

// Where the reference is cached: `<outDir>/<scene stem>_reference_<hash>.exr`, the hash taken
// over every file the scene read (name and bytes, in order) and the reference settings, so that
// a changed mesh or texture, or another setting, never finds a stale image. Error: one of
// `filesRead` cannot be read.
Expected<std::string> ReferenceCachePath(const std::string& outDir, const std::string& scenePath,
                                         const std::vector<std::string>& filesRead,
                                         const render::RenderSettings& reference);

// The reference image: read from `cachePath` when it exists, else rendered on `threads` threads
// and written there (with the scene and settings in its metadata). Progress goes to stdout
// unless `quiet`. Errors: the cached image cannot be read, or the rendered one written.
Expected<image::Image> LoadOrRenderReference(const std::string& cachePath,
                                             const std::string& scenePath,
                                             const render::World& world,
                                             const render::RenderSettings& reference, int threads,
                                             bool quiet);

}  // namespace rayfarm::trade
