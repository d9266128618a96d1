#include "common/render/pixel_trace.h"

#include <string>
#include <vector>

#include "common/render/integrator.h"
#include "common/render/local_renderer.h"

namespace rayfarm::render {

Expected<PixelTrace> TracePixel(const World& world, const RenderSettings& settings, int px, int py,
                                int sample) {
    if (px < 0 || py < 0 || px >= settings.width || py >= settings.height) {
        return Status::Error("pixel " + std::to_string(px) + "," + std::to_string(py) +
                             " is outside the " + std::to_string(settings.width) + "x" +
                             std::to_string(settings.height) + " frame");
    }
    const int count = settings.samplesPerAxis * settings.samplesPerAxis;
    if (sample < 0 || sample >= count) {
        return Status::Error("sample " + std::to_string(sample) + " is not one of the pixel's " +
                             std::to_string(count) + " (0 to " + std::to_string(count - 1) +
                             ": N x N = " + std::to_string(settings.samplesPerAxis) + "x" +
                             std::to_string(settings.samplesPerAxis) + ", row by row)");
    }
    RenderSettings whole = settings;
    whole.crop.reset();
    PixelTrace trace;
    trace.px = px;
    trace.py = py;
    trace.sample = sample;
    trace.samplesPerPixel = count;
    trace.tree = RayTree(sample);
    // The integrator traces every sample of the pixel, as the renderer does; the tree keeps
    // the one asked for.
    IntegratorOf<RayTree> integrator(world, whole, &trace.tree);
    std::vector<Color> radiance(static_cast<size_t>(count));
    RayCounts rays;
    integrator.SamplePixel(px, py, radiance.data(), rays);
    trace.tracedColor = trace.tree.tracedColor();
    trace.storedColor = radiance[size_t(sample)];
    // The pixel's value needs its neighbours' samples too: the renderer's one-pixel crop.
    RenderSettings onePixel = whole;
    onePixel.crop = CropWindow{px, py, px + 1, py + 1};
    trace.pixel = RenderLocal(world, onePixel, 1).image.at(0, 0);
    return trace;
}

}  // namespace rayfarm::render
