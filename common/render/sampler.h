#pragma once

#include <algorithm>
#include <cstdint>

#include "common/geometry/vec.h"
#include "common/render/decision.h"
#include "common/render/progressive_point.h"
#include "common/util/permutation.h"
#include "common/util/rng.h"

namespace rayfarm::render {

// Stratified random numbers for one camera sample, after Cook's distributed ray tracing:
// the N*N samples of a pixel each own one stratum of every 2-D decision (a point on a light,
// a gloss or translucency perturbation), and each decision shuffles the strata with its own
// permutation so that decisions are not correlated with each other or with the sample's
// position in the pixel. Everything is a pure function of (seed, pixel, sample, decision).
class StratifiedSampler {
public:
    StratifiedSampler(uint64_t seed, int px, int py, int sampleIndex, int samplesPerAxis)
        : StratifiedSampler(util::PixelHash(seed, uint32_t(px), uint32_t(py)), sampleIndex,
                            samplesPerAxis) {}
    // The same from the pixel's util::PixelHash, for a caller that keeps it across samples.
    // `pass` is an adaptive pixel's (adaptive_sampling.h): pass 0 is the uniform render's
    // sample, and each later pass takes the same strata with the next point inside each of
    // them (ProgressivePoint), so the passes together stay stratified.
    StratifiedSampler(uint64_t pixelHash, int sampleIndex, int samplesPerAxis, int pass = 0)
        : pixelHash_(pixelHash),
          sample_(uint32_t(sampleIndex)),
          samplesPerAxis_(uint32_t(samplesPerAxis)),
          pass_(uint32_t(pass)) {}

    // The jitter of the camera sample inside its own sub-pixel cell, in [0, 1)^2.
    Vec2 PixelJitter() const {
        util::Uniform2 u = ProgressivePoint::Get(
            util::HashKeyOfPixel(pixelHash_, sample_, uint64_t(Decision::kPixelJitter), 0), pass_);
        return {u.u, u.v};
    }

    // A point of [0, 1)^2 for decision `decision`, taking stratum `subIndex` of `subCount`
    // inside this sample's share: the pixel's samples x subCount strata together form a
    // jittered grid of samplesPerAxis x (samplesPerAxis * subCount) cells.
    Vec2 Get2D(uint64_t decision, int subIndex = 0, int subCount = 1) const {
        const uint32_t strata = samplesPerAxis_ * samplesPerAxis_ * uint32_t(subCount);
        // The permutation is shared by all samples of the pixel: hashed as sample 0.
        const uint64_t shuffle = util::HashKeyOfPixel(pixelHash_, 0, decision, kPermutationTag);
        const uint32_t stratum =
            util::PermuteIndex(sample_ * uint32_t(subCount) + uint32_t(subIndex), strata, shuffle);
        const uint32_t columns = samplesPerAxis_;
        const uint32_t rows = strata / columns;
        util::Uniform2 u = ProgressivePoint::Get(
            util::HashKeyOfPixel(pixelHash_, sample_, decision, uint64_t(subIndex) + 1), pass_);
        const uint32_t column = stratum % columns;
        const uint32_t row = stratum / columns;
        // Rounding can carry (k + 0.99999994) / n up to exactly 1; keep the half-open range.
        return {std::min((float(column) + u.u) / float(columns), kOneMinusEpsilon),
                std::min((float(row) + u.v) / float(rows), kOneMinusEpsilon)};
    }

private:
    static constexpr uint64_t kPermutationTag = 0xffffffffULL;
    static constexpr float kOneMinusEpsilon = 0x1.fffffep-1f;
    uint64_t pixelHash_;
    uint32_t sample_;
    uint32_t samplesPerAxis_;
    uint32_t pass_;
};

}  // namespace rayfarm::render
