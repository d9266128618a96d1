#pragma once

#include <cstdint>
#include <vector>

#include "common/geometry/vec.h"
#include "common/settings/setting_table.h"

namespace rayfarm::render {

// Adaptive sampling that keeps the image a function of the scene and the settings alone.
//
// A pixel takes its samples in *passes*: each pass is one NxN jittered grid, one sample in each
// of the pixel's sub-pixel cells. Pass p draws its random numbers from the pixel's own stream:
// pass 0 is the uniform image's grid, and each later pass takes every sample's same strata
// (its cell, its light, gloss and translucency strata) with the next point of a scrambled
// (0,2)-sequence inside each (render/progressive_point.h), so the passes together stay
// stratified: four passes of a 2x2 grid are as evenly spread as a 4x4 grid. After
// each pass the pixel's noise is estimated from its own samples only (PixelNoise), and the
// pixel takes another pass while the estimate is above the threshold, between the minimum and
// maximum pass counts. Nothing of a neighbour, a tile or a thread enters the decision, so a
// pixel takes the same passes whoever traces it.
//
// Reconstruction is unchanged: each cell holds the mean of its samples (one per pass) and the
// Gaussian over half a pixel weighs cells as before. A cell's mean is a function of its pixel,
// so the partial sums a tile computes for its neighbours' band pixels carry the extra samples
// as they are: a border partial needs nothing more.
struct AdaptiveSampling {
    // Defaults, limits and help: common/settings/setting_table.h.
    float noiseThreshold = settings::kNoiseThreshold.byDefault;
    int minSpp = settings::kMinSpp.byDefault;  // camera samples per pixel, at least
    int maxSpp = settings::kMaxSpp.byDefault;  // and at most
    bool operator==(const AdaptiveSampling&) const = default;
};

// How many passes a pixel takes, as a rule on what it has taken so far.
struct PassLimits {
    int minPasses = 1;
    int maxPasses = 1;
    float noiseThreshold = 0;

    // Whether a pixel that has taken `passes` passes, whose standard error is `standardError`,
    // takes another.
    bool WantsAnother(int passes, float standardError) const {
        if (passes < minPasses) return true;
        return passes < maxPasses && standardError > noiseThreshold;
    }
};

// The passes of `adaptive` over an NxN grid: its sample counts rounded up to whole grids, at
// least two (the noise estimate compares passes), and the maximum never below the minimum.
PassLimits PassLimitsOf(const AdaptiveSampling& adaptive, int samplesPerAxis);

// One pixel's samples as its passes arrive: the sum of each cell's samples, for the cell means
// reconstruction takes, and the sum of squares, for the noise estimate. Sized for a grid at
// construction and reused pixel after pixel (Reset), so sampling allocates nothing.
class PixelNoise {
public:
    explicit PixelNoise(int samplesPerAxis);

    void Reset();  // forget the pixel: no passes taken
    // One pass: radiance[c] is the sample of cell c, row-major over the NxN grid.
    void AddPass(const Color* radiance);

    int passes() const { return passes_; }
    // The standard error of the mean of the pixel's samples, in the largest channel: each
    // cell's samples spread about their own cell's mean (so an edge between cells is not
    // counted as noise, only what varies from pass to pass), pooled over the cells. Infinite
    // before two passes, when there is no spread to see.
    float StandardError() const;
    // The mean of cell c's samples; what the reconstruction weighs.
    Color CellMean(int cell) const { return cellSums_[size_t(cell)] / float(passes_); }

private:
    std::vector<Color> cellSums_;
    double sumSquares_[3] = {0, 0, 0};  // per channel, over every sample of the pixel
    int passes_ = 0;
};

}  // namespace rayfarm::render
