#include "common/image/ssim.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "common/image/srgb.h"

namespace rayfarm::image {
namespace {

constexpr int kRadius = 5;  // 11x11 window
constexpr double kSigma = 1.5;
constexpr double kC1 = (0.01 * 1.0) * (0.01 * 1.0);
constexpr double kC2 = (0.03 * 1.0) * (0.03 * 1.0);

std::array<double, 2 * kRadius + 1> GaussianWeights() {
    std::array<double, 2 * kRadius + 1> w{};
    for (int i = -kRadius; i <= kRadius; ++i) {
        const int index = i + kRadius;
        w[size_t(index)] = std::exp(-double(i * i) / (2.0 * kSigma * kSigma));
    }
    return w;
}

double Display(float linear) {
    if (!(linear > 0.0f)) return 0.0;  // also NaN
    return double(LinearToSrgb(std::min(linear, 1.0f)));
}

// The separable Gaussian blur of `plane` (width x height), windows cut at the border and
// renormalised. The 2-D window is the outer product of the 1-D one, so blurring rows then
// columns, each renormalised over its own cut, equals the renormalised 2-D window.
std::vector<double> Blur(const std::vector<double>& plane, int width, int height) {
    static const std::array<double, 2 * kRadius + 1> kWeights = GaussianWeights();
    std::vector<double> rows(plane.size()), out(plane.size());
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            double sum = 0, weight = 0;
            for (int k = std::max(-kRadius, -x); k <= std::min(kRadius, width - 1 - x); ++k) {
                const int tap = k + kRadius;  // 0 .. 2 kRadius
                const double w = kWeights[size_t(tap)];
                const int column = x + k;
                sum += w * plane[size_t(y) * width + size_t(column)];
                weight += w;
            }
            rows[size_t(y) * width + x] = sum / weight;
        }
    }
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            double sum = 0, weight = 0;
            for (int k = std::max(-kRadius, -y); k <= std::min(kRadius, height - 1 - y); ++k) {
                const int tap = k + kRadius;  // 0 .. 2 kRadius
                const double w = kWeights[size_t(tap)];
                const int row = y + k;
                sum += w * rows[size_t(row) * width + x];
                weight += w;
            }
            out[size_t(y) * width + x] = sum / weight;
        }
    }
    return out;
}

}  // namespace

Expected<double> Ssim(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height) {
        return Status::Error("images differ in size: " + std::to_string(a.width) + "x" +
                             std::to_string(a.height) + " vs " + std::to_string(b.width) + "x" +
                             std::to_string(b.height));
    }
    if (a.width <= 0 || a.height <= 0) return Status::Error("SSIM of an empty image");
    const int w = a.width, h = a.height;
    const size_t n = size_t(w) * size_t(h);
    RAYFARM_CHECK(a.pixels.size() == n && b.pixels.size() == n);

    double total = 0;
    std::vector<double> x(n), y(n), xx(n), yy(n), xy(n);
    for (int c = 0; c < 3; ++c) {
        for (size_t i = 0; i < n; ++i) {
            x[i] = Display(a.pixels[i][c]);
            y[i] = Display(b.pixels[i][c]);
            xx[i] = x[i] * x[i];
            yy[i] = y[i] * y[i];
            xy[i] = x[i] * y[i];
        }
        const std::vector<double> mx = Blur(x, w, h), my = Blur(y, w, h);
        const std::vector<double> mxx = Blur(xx, w, h), myy = Blur(yy, w, h), mxy = Blur(xy, w, h);
        for (size_t i = 0; i < n; ++i) {
            // Local (co)variances; rounding can make a variance slightly negative.
            const double vx = std::max(0.0, mxx[i] - mx[i] * mx[i]);
            const double vy = std::max(0.0, myy[i] - my[i] * my[i]);
            const double cxy = mxy[i] - mx[i] * my[i];
            total += ((2 * mx[i] * my[i] + kC1) * (2 * cxy + kC2)) /
                     ((mx[i] * mx[i] + my[i] * my[i] + kC1) * (vx + vy + kC2));
        }
    }
    return total / (3.0 * double(n));
}

}  // namespace rayfarm::image
