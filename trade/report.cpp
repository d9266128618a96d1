#include "trade/report.h"

#include <cstdio>

#include "trade/format_number.h"
#include "trade/pareto_front.h"

namespace rayfarm::trade {
namespace {

std::string CsvRow(const TradePoint& p, bool onFront) {
    const render::RenderSettings& s = p.settings;
    // Adaptive sampling's is the mean it chose, with two decimals.
    const std::string spp = s.adaptive ? FormatNumber("%.2f", SamplesPerPixel(p))
                                       : std::to_string(s.samplesPerAxis * s.samplesPerAxis);
    // Gloss and translucency samples are the camera samples (docs/trade.md): one column each
    // so that a reader of the CSV alone sees it.
    return p.family + "," + std::to_string(s.samplesPerAxis) + "," + spp + "," +
           std::to_string(s.lightSamples) + "," + spp + "," + std::to_string(s.maxDepth) + "," +
           FilterName(s.filter) + "," + FormatNumber("%.6f", p.seconds) + "," +
           std::to_string(p.rays) + "," +
           FormatNumber("%.0f", p.seconds > 0 ? double(p.rays) / p.seconds : 0.0) + "," +
           FormatNumber("%.6g", p.rmse) + "," + FormatNumber("%.3f", p.psnr) + "," +
           FormatNumber("%.5f", p.ssim) + "," + (onFront ? "1" : "0") + "," +
           std::to_string(p.repetitions) + "," +
           (s.adaptive ? FormatNumber("%g", s.adaptive->noiseThreshold) : "") + "\n";
}

// The flags of `rayfarm render` that give `s`'s quality.
std::string RenderFlags(const render::RenderSettings& s) {
    std::string flags = "--spp " + std::to_string(s.samplesPerAxis) + " --light-samples " +
                        std::to_string(s.lightSamples) + " --max-depth " +
                        std::to_string(s.maxDepth) + " --filter " + FilterName(s.filter);
    if (s.adaptive) {
        flags += " --adaptive --noise-threshold " + FormatNumber("%g", s.adaptive->noiseThreshold) +
                 " --min-spp " + std::to_string(s.adaptive->minSpp) + " --max-spp " +
                 std::to_string(s.adaptive->maxSpp);
    }
    return flags;
}

std::string CheapestLine(const std::vector<TradePoint>& points, double targetPsnr) {
    const std::optional<size_t> best = CheapestReaching(points, targetPsnr);
    char line[512];
    if (!best) {
        std::snprintf(line, sizeof line, "no setting measured reaches %.1f dB\n", targetPsnr);
        return line;
    }
    const TradePoint& p = points[*best];
    std::snprintf(line, sizeof line,
                  "cheapest setting reaching %.1f dB: %s (%.3f s, %.2f dB, SSIM %.4f): %s\n",
                  targetPsnr, ShortLabel(p.settings).c_str(), p.seconds, p.psnr, p.ssim,
                  RenderFlags(p.settings).c_str());
    return line;
}

// The uniform 4x4 grid the adaptive curve is set against: the spp sweep's, one light sample.
std::optional<size_t> UniformFourByFour(const std::vector<TradePoint>& points) {
    for (size_t i = 0; i < points.size(); ++i) {
        const render::RenderSettings& s = points[i].settings;
        if (!s.adaptive && s.samplesPerAxis == 4 && s.lightSamples == 1 &&
            s.filter == render::FilterKind::kGaussian) {
            return i;
        }
    }
    return std::nullopt;
}

}  // namespace

std::string TradeCsv(const std::vector<TradePoint>& points) {
    std::vector<bool> onFront(points.size(), false);
    for (size_t i : ParetoFront(points)) onFront[i] = true;
    std::string csv =
        "family,spp_per_axis,samples_per_pixel,light_samples,gloss_translucency_samples,"
        "max_depth,filter,seconds,rays,rays_per_second,rmse,psnr_db,ssim,pareto,renders,"
        "noise_threshold\n";
    for (size_t i = 0; i < points.size(); ++i) csv += CsvRow(points[i], onFront[i]);
    return csv;
}

std::string TradeTable(const std::vector<TradePoint>& points) {
    std::string table = "  setting              time (s)       rays   RMSE       PSNR (dB)  SSIM\n";
    for (size_t i : ParetoFront(points)) {
        const TradePoint& p = points[i];
        char line[160];
        std::snprintf(line, sizeof line, "  %-18s %9.3f %12llu   %-10.4g %7.2f   %.4f\n",
                      ShortLabel(p.settings).c_str(), p.seconds,
                      static_cast<unsigned long long>(p.rays), p.rmse, p.psnr, p.ssim);
        table += line;
    }
    return table;
}

std::string FrontSummary(const std::vector<TradePoint>& points, std::optional<double> targetPsnr) {
    std::string text = "\nPareto front of " + std::to_string(points.size()) +
                       " settings measured (each cuts the RMSE of every faster one by 1% or "
                       "more):\n";
    text += TradeTable(points);
    text +=
        "Gloss and translucency samples are the camera samples: each of the NxN samples of "
        "a pixel takes one stratum of every lobe, so 'spp' sweeps them too.\n";
    text += AdaptiveAgainstUniform(points);
    if (targetPsnr) text += CheapestLine(points, *targetPsnr);
    return text;
}

std::string AdaptiveAgainstUniform(const std::vector<TradePoint>& points) {
    const std::optional<size_t> uniform = UniformFourByFour(points);
    bool anyAdaptive = false;
    std::optional<size_t> best;
    for (size_t i = 0; i < points.size(); ++i) {
        if (!points[i].settings.adaptive) continue;
        anyAdaptive = true;
        if (!uniform || points[i].psnr < points[*uniform].psnr) continue;
        if (!best || points[i].seconds < points[*best].seconds) best = i;
    }
    if (!uniform || !anyAdaptive) return "";
    const TradePoint& u = points[*uniform];
    char line[512];
    if (!best) {
        std::snprintf(line, sizeof line,
                      "adaptive sampling: no threshold measured reaches uniform %s's %.2f dB "
                      "(%.3f s)\n",
                      ShortLabel(u.settings).c_str(), u.psnr, u.seconds);
        return line;
    }
    const TradePoint& a = points[*best];
    // "2.00x less time" when adaptive is faster, "1.50x more time" when it is slower.
    const bool faster = a.seconds <= u.seconds;
    const double ratio = faster ? (a.seconds > 0 ? u.seconds / a.seconds : 0.0)
                                : (u.seconds > 0 ? a.seconds / u.seconds : 0.0);
    std::snprintf(line, sizeof line,
                  "adaptive sampling: %s reaches uniform %s's %.2f dB (%.2f dB, %.1f samples per "
                  "pixel) in %.3f s against %.3f s: %.2fx %s time\n",
                  ShortLabel(a.settings).c_str(), ShortLabel(u.settings).c_str(), u.psnr, a.psnr,
                  SamplesPerPixel(a), a.seconds, u.seconds, ratio, faster ? "less" : "more");
    return line;
}

}  // namespace rayfarm::trade
