#include "common/render/adaptive_sampling.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rayfarm::render {

PassLimits PassLimitsOf(const AdaptiveSampling& adaptive, int samplesPerAxis) {
    const int grid = samplesPerAxis * samplesPerAxis;
    auto wholeGrids = [grid](int samples) { return (samples + grid - 1) / grid; };
    PassLimits limits;
    limits.minPasses = std::max(2, wholeGrids(adaptive.minSpp));
    limits.maxPasses = std::max(limits.minPasses, wholeGrids(adaptive.maxSpp));
    limits.noiseThreshold = adaptive.noiseThreshold;
    return limits;
}

PixelNoise::PixelNoise(int samplesPerAxis)
    : cellSums_(size_t(samplesPerAxis) * size_t(samplesPerAxis)) {}

void PixelNoise::Reset() {
    std::fill(cellSums_.begin(), cellSums_.end(), Color(0.0f));
    sumSquares_[0] = sumSquares_[1] = sumSquares_[2] = 0;
    passes_ = 0;
}

void PixelNoise::AddPass(const Color* radiance) {
    for (size_t c = 0; c < cellSums_.size(); ++c) {
        const Color& x = radiance[c];
        cellSums_[c] += x;
        for (int k = 0; k < 3; ++k) sumSquares_[k] += double(x[k]) * double(x[k]);
    }
    ++passes_;
}

float PixelNoise::StandardError() const {
    if (passes_ < 2) return std::numeric_limits<float>::infinity();
    const double cells = double(cellSums_.size());
    const double passes = double(passes_);
    double largest = 0;
    for (int k = 0; k < 3; ++k) {
        // Sum over cells of the squared deviations from the cell's mean: sum x^2 - S_c^2 / P.
        double withinCells = sumSquares_[k];
        for (const Color& s : cellSums_) withinCells -= double(s[k]) * double(s[k]) / passes;
        const double variance = std::max(0.0, withinCells) / (cells * (passes - 1));
        // The pixel's mean averages cells x passes samples.
        largest = std::max(largest, variance / (cells * passes));
    }
    return float(std::sqrt(largest));
}

}  // namespace rayfarm::render
