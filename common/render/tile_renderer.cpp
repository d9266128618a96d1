#include "common/render/tile_renderer.h"

#include "common/render/reconstruction.h"
#include "common/util/stopwatch.h"

namespace rayfarm::render {

TileRenderer::TileRenderer(const World& world, const RenderSettings& settings)
    : settings_(settings),
      integrator_(world, settings),
      filter_(settings.filter, settings.samplesPerAxis, settings.filterSigma),
      layout_(settings.width, settings.height, settings.tileSize, filter_) {}

TileResult TileRenderer::Render(int tileIndex) {
    util::Stopwatch clock;
    TileResult result;
    result.tileIndex = tileIndex;
    result.rect = layout_.Tile(tileIndex);
    const TileRect& r = result.rect;
    const int n = settings_.samplesPerAxis;
    const int gridWidth = r.width() * n;
    samples_.resize(size_t(gridWidth) * r.height() * n);

    pixelSamples_.resize(size_t(n) * n);
    for (int py = r.y0; py < r.y1; ++py) {
        for (int px = r.x0; px < r.x1; ++px) {
            integrator_.SamplePixel(px, py, pixelSamples_.data(), result.rays);
            for (int s = 0; s < n * n; ++s) {
                const int gx = (px - r.x0) * n + s % n;
                const int gy = (py - r.y0) * n + s / n;
                samples_[size_t(gy) * gridWidth + gx] = pixelSamples_[size_t(s)];
            }
        }
    }

    const int sx0 = r.x0 * n, sy0 = r.y0 * n;
    auto sampleAt = [&](int sx, int sy) {
        return samples_[size_t(sy - sy0) * gridWidth + size_t(sx - sx0)];
    };
    for (int py = r.y0; py < r.y1; ++py) {
        for (int px = r.x0; px < r.x1; ++px) {
            if (layout_.IsInterior(r, px, py)) {
                result.interiorPixels.push_back(ReconstructPixel(
                    filter_, px, py, settings_.width, settings_.height, sampleAt));
            }
        }
    }
    layout_.ForEachBorderPartial(r, [&](int px, int py, int k) {
        result.borderPartials.push_back(PartialSum(filter_, px, py, px + NeighbourDx(k),
                                                   py + NeighbourDy(k), sampleAt));
    });
    result.seconds = clock.Seconds();
    return result;
}

}  // namespace rayfarm::render
