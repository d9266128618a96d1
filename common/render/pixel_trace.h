#pragma once

#include "common/render/ray_tree.h"
#include "common/render/settings.h"
#include "common/render/world.h"
#include "common/util/status.h"

namespace rayfarm::render {

// One camera sample of one pixel, traced by the renderer's own integrator with an observer
// (IntegratorOf<RayTree>): the same rays and random numbers as in the image, since each is a
// function of the seed, the pixel, the sample and the decision.
struct PixelTrace {
    int px = 0, py = 0;
    int sample = 0;  // its sub-pixel cell, row-major in the pixel's N x N grid
    int samplesPerPixel = 0;
    RayTree tree{0};
    // The sample's colour as traced, and as the image's reconstruction takes it (black where
    // the traced colour is NaN or infinite).
    Color tracedColor{0.0f}, storedColor{0.0f};
    // The pixel as the image holds it: the filter over its own and its neighbours' samples.
    Color pixel{0.0f};
};

// Traces sample `sample` of pixel (px, py) under `settings` (its crop is ignored) and renders
// the pixel's value. Errors: the pixel outside the frame, the sample outside the pixel's N*N.
Expected<PixelTrace> TracePixel(const World& world, const RenderSettings& settings, int px, int py,
                                int sample);

}  // namespace rayfarm::render
