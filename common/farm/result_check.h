#pragma once

#include <cstddef>

#include "common/render/settings.h"
#include "common/render/tile.h"
#include "common/util/status.h"

namespace rayfarm::farm {

// What the coordinator knows a result of one tile must look like before it lets the result
// touch the image: a worker is a peer on the network, and a well-formed message can still
// carry forged pixels. Which copy it answers (render, tile, attempt, dealt to this worker) is
// the TileBook's to check; everything the bytes themselves claim is checked here.
class ResultCheck {
public:
    // `lightCount` is the scene's, for the ray-count bound (render/ray_bounds.h).
    ResultCheck(const render::FrameLayout& layout, const render::RenderSettings& settings,
                size_t lightCount);

    // Ok, or the first thing wrong, for the log: the tile index against `tileIndex` (the key's),
    // the rectangle, the number of interior pixels and border partials, every colour and
    // partial sum finite and non-negative (a sample is a sum of non-negative light, filter
    // weights are positive), the seconds finite and non-negative, camera rays exactly pixels x
    // samples per pixel (with adaptive sampling, whole grids per pixel between the fewest and
    // the most passes) and every other kind within what the settings and lights allow.
    [[nodiscard]] Status Check(const render::TileResult& result, int tileIndex) const;

private:
    const render::FrameLayout& layout_;
    render::RayCounts mostPerCameraRay_;
    render::PassLimits passes_;  // one pass each, unless the settings are adaptive
};

}  // namespace rayfarm::farm
