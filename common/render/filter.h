#pragma once

#include <vector>

#include "common/render/settings.h"

namespace rayfarm::render {

// The reconstruction filter over the sub-pixel grid. A pixel's value is the weighted mean of
// the camera samples in a square window of sub-pixel cells centred on the pixel: its own NxN
// cells plus `extent` cells into each neighbour. For the Gaussian, extent = N/2 (rounded
// down), so the support reaches half a pixel into each neighbour: 8x8 cells at 4x4 samples.
// The box filter uses the pixel's own cells only (extent 0). Weights depend on the cell
// centre's offset from the pixel centre only, so every pixel, tile and worker uses the very
// same table.
class Filter {
public:
    Filter(FilterKind kind, int samplesPerAxis, float sigmaPixels);

    int samplesPerAxis() const { return n_; }
    int extent() const { return extent_; }
    int windowSide() const { return n_ + 2 * extent_; }
    // Weight of the window cell (i, j), 0 <= i, j < windowSide(); unnormalised.
    float Weight(int i, int j) const { return weights_[size_t(j) * windowSide() + i]; }
    // WeightSum (reconstruction.h) of a pixel whose 3x3 neighbourhood lies in the image: the
    // same for all of them, so made once.
    float InteriorWeightSum() const { return interiorWeightSum_; }

private:
    int n_;
    int extent_;
    std::vector<float> weights_;
    float interiorWeightSum_ = 0;
};

}  // namespace rayfarm::render
