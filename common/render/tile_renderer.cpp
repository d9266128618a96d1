#include "common/render/tile_renderer.h"

#include <algorithm>

#include "common/render/reconstruction.h"
#include "common/util/stopwatch.h"

namespace rayfarm::render {

TileMemory TileMemoryOf(const RenderSettings& settings) {
    // Tile 0 is the largest: only the last row and column of tiles are cut by the frame.
    const uint64_t w = uint64_t(std::min(settings.tileSize, settings.width));
    const uint64_t h = uint64_t(std::min(settings.tileSize, settings.height));
    const uint64_t n = uint64_t(settings.samplesPerAxis);
    // Band pixels lie on the tile's edge or just outside it; each takes at most one partial
    // sum from every pixel of its neighbourhood.
    const uint64_t grown = (w + 2) * (h + 2);
    const uint64_t inner = w > 2 && h > 2 ? (w - 2) * (h - 2) : 0;
    const uint64_t partials = (grown - inner) * uint64_t(kNeighbourhood);
    TileMemory memory;
    memory.sampleGridBytes = w * n * h * n * sizeof(Color);
    memory.resultBytes = (w * h + partials) * sizeof(Color);
    return memory;
}

TileRenderer::TileRenderer(const World& world, const RenderSettings& settings)
    : settings_(settings),
      integrator_(world, settings),
      filter_(settings.filter, settings.samplesPerAxis, settings.filterSigma),
      layout_(settings, filter_),
      passLimits_(settings.adaptive ? PassLimitsOf(*settings.adaptive, settings.samplesPerAxis)
                                    : PassLimits{}),
      pixelNoise_(settings.adaptive ? settings.samplesPerAxis : 0) {}

void TileRenderer::SampleAdaptively(int px, int py, Color* gridCell, int gridWidth,
                                    RayCounts& rays) {
    const int n = settings_.samplesPerAxis;
    pixelNoise_.Reset();
    do {
        integrator_.SamplePixel(px, py, pixelSamples_.data(), rays, pixelNoise_.passes());
        pixelNoise_.AddPass(pixelSamples_.data());
    } while (passLimits_.WantsAnother(pixelNoise_.passes(), pixelNoise_.StandardError()));
    for (int s = 0; s < n * n; ++s) {
        gridCell[size_t(s / n) * size_t(gridWidth) + size_t(s % n)] = pixelNoise_.CellMean(s);
    }
}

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
            if (settings_.adaptive) {
                Color* gridCell = &samples_[size_t((py - r.y0) * n) * size_t(gridWidth) +
                                            size_t((px - r.x0) * n)];
                SampleAdaptively(px, py, gridCell, gridWidth, result.rays);
                continue;
            }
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
    const TileRect inner = layout_.InteriorOf(r);
    result.interiorPixels.reserve(size_t(inner.pixels()));
    for (int py = inner.y0; py < inner.y1; ++py) {
        for (int px = inner.x0; px < inner.x1; ++px) {
            result.interiorPixels.push_back(
                ReconstructPixel(filter_, px, py, settings_.width, settings_.height, sampleAt));
        }
    }
    layout_.ForEachBorderPartial(r, [&](int px, int py, int k) {
        result.borderPartials.push_back(
            PartialSum(filter_, px, py, px + NeighbourDx(k), py + NeighbourDy(k), sampleAt));
    });
    result.seconds = clock.Seconds();
    return result;
}

}  // namespace rayfarm::render
