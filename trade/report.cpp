#include "trade/report.h"

#include <cstdio>

#include "trade/format_number.h"
#include "trade/pareto_front.h"

namespace rayfarm::trade {
namespace {

std::string CsvRow(const TradePoint& p, bool onFront) {
    const render::RenderSettings& s = p.settings;
    const int spp = s.samplesPerAxis * s.samplesPerAxis;
    // Gloss and translucency samples are the camera samples (docs/trade.md): one column each
    // so that a reader of the CSV alone sees it.
    return p.family + "," + std::to_string(s.samplesPerAxis) + "," + std::to_string(spp) + "," +
           std::to_string(s.lightSamples) + "," + std::to_string(spp) + "," +
           std::to_string(s.maxDepth) + "," + FilterName(s.filter) + "," +
           FormatNumber("%.6f", p.seconds) + "," + std::to_string(p.rays) + "," +
           FormatNumber("%.0f", p.seconds > 0 ? double(p.rays) / p.seconds : 0.0) + "," +
           FormatNumber("%.6g", p.rmse) + "," + FormatNumber("%.3f", p.psnr) + "," +
           FormatNumber("%.5f", p.ssim) + "," + (onFront ? "1" : "0") + "," +
           std::to_string(p.repetitions) + "\n";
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
                  "cheapest setting reaching %.1f dB: %s (%.3f s, %.2f dB, SSIM %.4f): "
                  "--spp %d --light-samples %d --max-depth %d --filter %s\n",
                  targetPsnr, ShortLabel(p.settings).c_str(), p.seconds, p.psnr, p.ssim,
                  p.settings.samplesPerAxis, p.settings.lightSamples, p.settings.maxDepth,
                  FilterName(p.settings.filter));
    return line;
}

}  // namespace

std::string TradeCsv(const std::vector<TradePoint>& points) {
    std::vector<bool> onFront(points.size(), false);
    for (size_t i : ParetoFront(points)) onFront[i] = true;
    std::string csv =
        "family,spp_per_axis,samples_per_pixel,light_samples,gloss_translucency_samples,"
        "max_depth,filter,seconds,rays,rays_per_second,rmse,psnr_db,ssim,pareto,renders\n";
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
    if (targetPsnr) text += CheapestLine(points, *targetPsnr);
    return text;
}

}  // namespace rayfarm::trade
