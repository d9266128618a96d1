#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "common/render/adaptive_sampling.h"
#include "common/render/crop_window.h"
#include "common/settings/setting_table.h"

namespace rayfarm::render {

enum class FilterKind { kGaussian, kBox };

// Everything that decides the bytes of an image besides the scene. Two renders with the same
// scene and the same RenderSettings produce the same image, whatever threads, tiles or workers.
// (Tile size is here because the farm ships it, but it never changes the image; a crop
// chooses which of the frame's pixels the image holds, never their values.)
struct RenderSettings {
    // Defaults, limits and help: common/settings/setting_table.h.
    int width = settings::kWidth.byDefault;
    int height = settings::kHeight.byDefault;
    // N: an NxN jittered grid of camera samples per pixel
    int samplesPerAxis = settings::kSamplesPerAxis.byDefault;
    uint64_t seed = settings::kSeed.byDefault;     // the root of every random number
    int maxDepth = settings::kMaxDepth.byDefault;  // longest ray tree, the eye ray being depth 1
    // shadow rays per spherical light per camera sample
    int lightSamples = settings::kLightSamples.byDefault;
    FilterKind filter = FilterKind::kGaussian;             // settings::kFilter.byDefault
    float filterSigma = settings::kFilterSigma.byDefault;  // Gaussian standard deviation, pixels
    // secondary rays weighted less than this are skipped
    float minContribution = settings::kMinContribution.byDefault;
    int tileSize = settings::kTileSize.byDefault;  // pixels per tile side
    // Only these pixels are rendered, and the image is the window's size; each holds the
    // bytes it holds in the whole frame's image. Unset: the whole frame (settings::kCrop).
    std::optional<CropWindow> crop;
    // Set: each pixel takes further NxN grids while its own noise estimate says so
    // (adaptive_sampling.h). Unset: every pixel takes one grid (settings::kAdaptive).
    std::optional<AdaptiveSampling> adaptive;

    // A one-line human summary, also stored in image metadata.
    std::string Describe() const;
};

}  // namespace rayfarm::render
