#pragma once

#include <algorithm>

#include "common/geometry/vec.h"
#include "common/render/filter.h"

namespace rayfarm::render {

// The one reconstruction function of the product: every path (a local thread, a worker, the
// coordinator) computes a pixel with it, in the same order of floating-point operations, so
// the image does not depend on where its samples were traced.
//
// The filter window of pixel p reaches less than one pixel out, so it covers cells of the 3x3
// pixels around p. The weighted sum is grouped by those source pixels: a *partial* is the sum
// over the cells of one source pixel q, and the pixel is the sum of the nine partials in a
// fixed order, over the weight sum. A partial needs only q's samples, so whoever traced q can
// compute it, and a pixel on a tile border is finished from partials sent by each tile it
// touches, never from raw samples: that is what keeps the farm's traffic small.

// The source pixels of a window, in the fixed order of summation: row-major over the 3x3
// neighbourhood, (dx, dy) = (-1, -1), (0, -1), (1, -1), (-1, 0), ...
inline constexpr int kNeighbourhood = 9;
inline constexpr int NeighbourDx(int k) { return k % 3 - 1; }
inline constexpr int NeighbourDy(int k) { return k / 3 - 1; }

// Weighted sum of the cells of source pixel (qx, qy) inside the window of pixel (px, py).
// `sampleAt(sx, sy)` returns the sample of global sub-pixel cell (sx, sy), for cells of q only.
template <typename SampleAt>
Color PartialSum(const Filter& filter, int px, int py, int qx, int qy, const SampleAt& sampleAt) {
    const int n = filter.samplesPerAxis();
    const int e = filter.extent();
    const int sx0 = px * n - e, sy0 = py * n - e;  // window origin, in cells
    const int iBegin = std::max(0, qx * n - sx0),
              iEnd = std::min(filter.windowSide(), (qx + 1) * n - sx0);
    const int jBegin = std::max(0, qy * n - sy0),
              jEnd = std::min(filter.windowSide(), (qy + 1) * n - sy0);
    Color sum(0.0f);
    for (int j = jBegin; j < jEnd; ++j) {
        for (int i = iBegin; i < iEnd; ++i) sum += filter.Weight(i, j) * sampleAt(sx0 + i, sy0 + j);
    }
    return sum;
}

// The weight of the window of pixel (px, py) over the cells that exist in a width x height
// image, summed in the same grouping as the partials.
inline float ClippedWeightSum(const Filter& filter, int px, int py, int width, int height) {
    const int n = filter.samplesPerAxis();
    const int e = filter.extent();
    const int sx0 = px * n - e, sy0 = py * n - e;
    float total = 0.0f;
    for (int k = 0; k < kNeighbourhood; ++k) {
        const int qx = px + NeighbourDx(k), qy = py + NeighbourDy(k);
        if (qx < 0 || qy < 0 || qx >= width || qy >= height) continue;
        const int iBegin = std::max(0, qx * n - sx0),
                  iEnd = std::min(filter.windowSide(), (qx + 1) * n - sx0);
        const int jBegin = std::max(0, qy * n - sy0),
                  jEnd = std::min(filter.windowSide(), (qy + 1) * n - sy0);
        float part = 0.0f;
        for (int j = jBegin; j < jEnd; ++j) {
            for (int i = iBegin; i < iEnd; ++i) part += filter.Weight(i, j);
        }
        total += part;
    }
    return total;
}

// The same, with the filter's copy for the pixels that have all nine neighbours: the sum
// runs over cell ranges relative to the pixel, so it is one value for all of them.
inline float WeightSum(const Filter& filter, int px, int py, int width, int height) {
    if (px > 0 && py > 0 && px + 1 < width && py + 1 < height) return filter.InteriorWeightSum();
    return ClippedWeightSum(filter, px, py, width, height);
}

// Finishes pixel (px, py) from its partials: `partialOf(k)` returns the partial of source
// pixel k (see kNeighbourhood) and is called only for source pixels inside the image.
template <typename PartialOf>
Color CombinePartials(const Filter& filter, int px, int py, int width, int height,
                      const PartialOf& partialOf) {
    Color sum(0.0f);
    for (int k = 0; k < kNeighbourhood; ++k) {
        const int qx = px + NeighbourDx(k), qy = py + NeighbourDy(k);
        if (qx < 0 || qy < 0 || qx >= width || qy >= height) continue;
        sum += partialOf(k);
    }
    return sum / WeightSum(filter, px, py, width, height);
}

// A pixel from samples at hand for its whole window.
template <typename SampleAt>
Color ReconstructPixel(const Filter& filter, int px, int py, int width, int height,
                       const SampleAt& sampleAt) {
    return CombinePartials(filter, px, py, width, height, [&](int k) {
        return PartialSum(filter, px, py, px + NeighbourDx(k), py + NeighbourDy(k), sampleAt);
    });
}

}  // namespace rayfarm::render
