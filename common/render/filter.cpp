#include "common/render/filter.h"

#include <cmath>

#include "common/render/reconstruction.h"
#include "common/util/check.h"

namespace rayfarm::render {

Filter::Filter(FilterKind kind, int samplesPerAxis, float sigmaPixels)
    : n_(samplesPerAxis), extent_(kind == FilterKind::kGaussian ? samplesPerAxis / 2 : 0) {
    RAYFARM_CHECK(n_ >= 1);
    const int side = windowSide();
    weights_.resize(size_t(side) * side);
    // Cell centres in pixel units, relative to the pixel centre.
    const double cell = 1.0 / n_;
    const double sigma = double(sigmaPixels);
    for (int j = 0; j < side; ++j) {
        for (int i = 0; i < side; ++i) {
            double dx = (i - extent_ + 0.5) * cell - 0.5;
            double dy = (j - extent_ + 0.5) * cell - 0.5;
            double w = 1.0;
            if (kind == FilterKind::kGaussian) {
                RAYFARM_CHECK(sigma > 0);
                w = std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
            }
            weights_[size_t(j) * side + i] = float(w);
        }
    }
    interiorWeightSum_ = ClippedWeightSum(*this, 1, 1, 3, 3);  // pixel (1, 1) of a 3x3 image
}

}  // namespace rayfarm::render
