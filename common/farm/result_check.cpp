#include "common/farm/result_check.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "common/render/ray_bounds.h"

namespace rayfarm::farm {
namespace {

bool FiniteAndNonNegative(const Color& c) {
    for (int k = 0; k < 3; ++k) {
        if (!(std::isfinite(c[k]) && c[k] >= 0.0f)) return false;
    }
    return true;
}

// The index of the first colour that is not finite and non-negative, or -1.
long FirstBadColor(const std::vector<Color>& colors) {
    for (size_t i = 0; i < colors.size(); ++i) {
        if (!FiniteAndNonNegative(colors[i])) return long(i);
    }
    return -1;
}

std::string Describe(const Color& c) {
    char text[96];
    std::snprintf(text, sizeof text, "(%g, %g, %g)", double(c[0]), double(c[1]), double(c[2]));
    return text;
}

Status TooMany(const char* kind, uint64_t claimed, uint64_t most) {
    return Status::Error(std::string(kind) + " rays " + std::to_string(claimed) +
                         " exceed the most the settings allow, " + std::to_string(most));
}

// The tile's ray counts against what its camera rays may trace: `grid` camera rays a pass
// (one NxN grid of every pixel, `perGrid` a pixel), exactly one pass without adaptive sampling
// and whole grids between the fewest and the most passes with it; and no more secondary rays
// than `most` of each kind per camera ray.
Status CheckRayCounts(const render::RayCounts& rays, uint64_t grid, uint64_t perGrid,
                      const render::PassLimits& passes, const render::RayCounts& most) {
    const uint64_t fewest = render::SaturatingMultiply(grid, uint64_t(passes.minPasses));
    const uint64_t cameraRays = render::SaturatingMultiply(grid, uint64_t(passes.maxPasses));
    if (passes.maxPasses == 1 && rays.camera != cameraRays) {
        return Status::Error("camera rays " + std::to_string(rays.camera) +
                             ", the tile traces exactly " + std::to_string(cameraRays));
    }
    // Adaptive: each pixel traces whole grids, between the fewest passes and the most.
    if (passes.maxPasses > 1 && (rays.camera < fewest || rays.camera > cameraRays ||
                                 (perGrid > 0 && rays.camera % perGrid != 0))) {
        return Status::Error("camera rays " + std::to_string(rays.camera) +
                             ", the tile traces whole grids from " + std::to_string(fewest) +
                             " to " + std::to_string(cameraRays));
    }
    if (uint64_t m = render::SaturatingMultiply(cameraRays, most.shadow); rays.shadow > m) {
        return TooMany("shadow", rays.shadow, m);
    }
    if (uint64_t m = render::SaturatingMultiply(cameraRays, most.reflection); rays.reflection > m) {
        return TooMany("reflection", rays.reflection, m);
    }
    if (uint64_t m = render::SaturatingMultiply(cameraRays, most.refraction); rays.refraction > m) {
        return TooMany("refraction", rays.refraction, m);
    }
    return Status::Ok();
}

}  // namespace

ResultCheck::ResultCheck(const render::FrameLayout& layout, const render::RenderSettings& settings,
                         size_t lightCount)
    : layout_(layout),
      mostPerCameraRay_(render::MostRaysPerCameraRay(settings, lightCount)),
      passes_(settings.adaptive ? render::PassLimitsOf(*settings.adaptive, settings.samplesPerAxis)
                                : render::PassLimits{}) {}

Status ResultCheck::Check(const render::TileResult& result, int tileIndex) const {
    if (tileIndex < 0 || tileIndex >= layout_.tileCount() || result.tileIndex != tileIndex) {
        return Status::Error("result of tile " + std::to_string(result.tileIndex) +
                             " for a job of tile " + std::to_string(tileIndex));
    }
    const render::TileRect rect = layout_.Tile(tileIndex);
    if (!(result.rect == rect)) {
        return Status::Error("rectangle [" + std::to_string(result.rect.x0) + ", " +
                             std::to_string(result.rect.x1) + ") x [" +
                             std::to_string(result.rect.y0) + ", " +
                             std::to_string(result.rect.y1) + ") is not the tile's");
    }
    const size_t interior = size_t(layout_.InteriorOf(rect).pixels());
    size_t partials = 0;
    layout_.ForEachBorderPartial(rect, [&](int, int, int) { ++partials; });
    if (result.interiorPixels.size() != interior || result.borderPartials.size() != partials) {
        return Status::Error(std::to_string(result.interiorPixels.size()) + " pixels and " +
                             std::to_string(result.borderPartials.size()) +
                             " partials; the tile has " + std::to_string(interior) + " and " +
                             std::to_string(partials));
    }
    if (long bad = FirstBadColor(result.interiorPixels); bad >= 0) {
        return Status::Error("pixel " + std::to_string(bad) + " is " +
                             Describe(result.interiorPixels[size_t(bad)]) +
                             ": not finite and non-negative");
    }
    if (long bad = FirstBadColor(result.borderPartials); bad >= 0) {
        return Status::Error("partial sum " + std::to_string(bad) + " is " +
                             Describe(result.borderPartials[size_t(bad)]) +
                             ": not finite and non-negative");
    }
    if (!(std::isfinite(result.seconds) && result.seconds >= 0)) {
        return Status::Error("render time " + std::to_string(result.seconds) + " s");
    }
    // One grid of every pixel, the camera rays of a pass.
    const uint64_t grid = render::SaturatingMultiply(
        mostPerCameraRay_.camera, uint64_t(rect.pixels()) * uint64_t(layout_.samplesPerPixel()));
    const uint64_t perGrid = uint64_t(layout_.samplesPerPixel()) * mostPerCameraRay_.camera;
    return CheckRayCounts(result.rays, grid, perGrid, passes_, mostPerCameraRay_);
}

}  // namespace rayfarm::farm
