#include "trade/measurement.h"

#include <algorithm>

#include "common/image/compare.h"
#include "common/image/ssim.h"
#include "common/render/local_renderer.h"
#include "trade/budget.h"

namespace rayfarm::trade {

double Median(std::vector<double> values) {
    if (values.empty()) return 0;
    std::sort(values.begin(), values.end());
    const size_t mid = values.size() / 2;
    return values.size() % 2 ? values[mid] : 0.5 * (values[mid - 1] + values[mid]);
}

Expected<TradePoint> Measure(const TradePoint& planned, const render::World& world,
                             const image::Image& reference, int threads, int repetitions) {
    TradePoint p = planned;
    image::Image image;
    std::vector<double> times;
    double total = 0;
    while (WantsAnotherRepetition(int(times.size()), total, repetitions)) {
        render::RenderOutput out = render::RenderLocal(world, p.settings, threads);
        if (times.empty()) image = std::move(out.image);
        times.push_back(out.seconds);
        total += out.seconds;
        p.rays = out.rays.total();
        p.cameraRays = out.rays.camera;
    }
    p.seconds = Median(times);
    p.repetitions = int(times.size());
    Expected<image::Comparison> comparison = image::Compare(image, reference);
    if (!comparison) return comparison.status();
    Expected<double> ssim = image::Ssim(image, reference);
    if (!ssim) return ssim.status();
    p.rmse = comparison->rmse;
    p.psnr = comparison->psnr;
    p.ssim = *ssim;
    return p;
}

}  // namespace rayfarm::trade
