#pragma once

// The pieces of `rayfarm trade` that are pure functions of the measurements: the Pareto front,
// the CSV, the table and the gnuplot script. Header-only so they need no build change.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "common/render/settings.h"

namespace rayfarm::cli {

// One setting tried, and what it cost and bought.
struct TradePoint {
    std::string family;  // the knob swept: "spp", "light-samples", "depth", "filter", "grid"
    render::RenderSettings settings;
    double seconds = 0;  // wall time, median of the repeats
    uint64_t rays = 0;
    double rmse = 0, psnr = 0, ssim = 0;
};

inline std::string ShortLabel(const render::RenderSettings& s) {
    return std::to_string(s.samplesPerAxis) + "x" + std::to_string(s.samplesPerAxis) + " L" +
           std::to_string(s.lightSamples) + " d" + std::to_string(s.maxDepth) +
           (s.filter == render::FilterKind::kBox ? " box" : "");
}

// Indices of the points no other point dominates (as fast or faster and as accurate or more),
// in order of increasing time and so of decreasing RMSE. A point must cut the RMSE of every
// faster point by at least `minGain` (1%) to join: settings that only buy noise-level gains
// are not a trade worth drawing.
inline std::vector<size_t> ParetoFront(const std::vector<TradePoint>& points,
                                       double minGain = 0.01) {
    std::vector<size_t> order(points.size());
    std::iota(order.begin(), order.end(), size_t(0));
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        if (points[a].seconds != points[b].seconds) return points[a].seconds < points[b].seconds;
        return points[a].rmse < points[b].rmse;
    });
    // A setting whose image is bit for bit that of a setting asking for less (more light
    // samples under point lights, a depth limit never reached) costs the same work; its time
    // differs only by noise, so only the lesser setting may stand for it.
    auto redundant = [&](size_t i) {
        const render::RenderSettings& a = points[i].settings;
        for (size_t j = 0; j < points.size(); ++j) {
            const render::RenderSettings& b = points[j].settings;
            if (j == i || points[j].rmse != points[i].rmse) continue;
            if (b.samplesPerAxis == a.samplesPerAxis && b.filter == a.filter &&
                b.lightSamples <= a.lightSamples && b.maxDepth <= a.maxDepth &&
                (b.lightSamples < a.lightSamples || b.maxDepth < a.maxDepth)) {
                return true;
            }
        }
        return false;
    };
    std::vector<size_t> front;
    double bestRmse = INFINITY;
    for (size_t i : order) {
        if (redundant(i)) continue;
        // Sorted by time, a point is on the front iff it beats every faster point's error.
        if (points[i].rmse < bestRmse * (1.0 - minGain)) {
            front.push_back(i);
            bestRmse = points[i].rmse;
        }
    }
    return front;
}

// The fastest point whose PSNR reaches `targetPsnr`, if any. It is on the front (minGain 0):
// a faster point as accurate would dominate it. Taking it from the front also makes a lesser
// setting with the same image stand for its redundant twins.
inline std::optional<size_t> CheapestReaching(const std::vector<TradePoint>& points,
                                              double targetPsnr) {
    for (size_t i : ParetoFront(points, 0.0)) {
        if (points[i].psnr >= targetPsnr) return i;
    }
    return std::nullopt;
}

inline std::string FormatNumber(const char* format, double value) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, format, value);
    return buffer;
}

inline std::string TradeCsv(const std::vector<TradePoint>& points) {
    std::vector<bool> onFront(points.size(), false);
    for (size_t i : ParetoFront(points)) onFront[i] = true;
    std::string csv =
        "family,spp_per_axis,samples_per_pixel,light_samples,gloss_translucency_samples,"
        "max_depth,filter,seconds,rays,rays_per_second,rmse,psnr_db,ssim,pareto\n";
    for (size_t i = 0; i < points.size(); ++i) {
        const TradePoint& p = points[i];
        const render::RenderSettings& s = p.settings;
        const int spp = s.samplesPerAxis * s.samplesPerAxis;
        csv += p.family + "," + std::to_string(s.samplesPerAxis) + "," + std::to_string(spp) +
               "," + std::to_string(s.lightSamples) + "," + std::to_string(spp) + "," +
               std::to_string(s.maxDepth) + "," +
               (s.filter == render::FilterKind::kBox ? "box" : "gaussian") + "," +
               FormatNumber("%.6f", p.seconds) + "," + std::to_string(p.rays) + "," +
               FormatNumber("%.0f", p.seconds > 0 ? double(p.rays) / p.seconds : 0.0) + "," +
               FormatNumber("%.6g", p.rmse) + "," + FormatNumber("%.3f", p.psnr) + "," +
               FormatNumber("%.5f", p.ssim) + "," + (onFront[i] ? "1" : "0") + "\n";
    }
    return csv;
}

// The front as an aligned table, with each point's speed-up over the last (most accurate) one.
inline std::string TradeTable(const std::vector<TradePoint>& points) {
    const std::vector<size_t> front = ParetoFront(points);
    std::string table = "  setting              time (s)       rays   RMSE       PSNR (dB)  SSIM\n";
    for (size_t i : front) {
        const TradePoint& p = points[i];
        char line[160];
        std::snprintf(line, sizeof line, "  %-18s %9.3f %12llu   %-10.4g %7.2f   %.4f\n",
                      ShortLabel(p.settings).c_str(), p.seconds,
                      static_cast<unsigned long long>(p.rays), p.rmse, p.psnr, p.ssim);
        table += line;
    }
    return table;
}

// Gnuplot data: one block per family (the points), then one block for the front, blocks
// separated by two blank lines so that `index` picks them.
inline std::string GnuplotData(const std::vector<TradePoint>& points,
                               const std::vector<std::string>& families) {
    std::string data;
    for (const std::string& family : families) {
        data += "# " + family + "\n";
        for (const TradePoint& p : points) {
            if (p.family != family) continue;
            data += FormatNumber("%.6g", p.seconds) + " " + FormatNumber("%.6g", p.rmse) +
                    " \"" + ShortLabel(p.settings) + "\"\n";
        }
        data += "\n\n";
    }
    data += "# pareto front: time, rmse, label\n";
    for (size_t i : ParetoFront(points)) {
        data += FormatNumber("%.6g", points[i].seconds) + " " +
                FormatNumber("%.6g", points[i].rmse) + " \"" + ShortLabel(points[i].settings) +
                FormatNumber(" (%.1f dB)", points[i].psnr) + "\"\n";
    }
    return data;
}

// Error against time on log axes: every setting a point coloured by the knob it sweeps, the
// Pareto front a line with each of its settings labelled to its right (the ranges leave room).
inline std::string GnuplotScript(const std::string& dataPath, const std::string& pngPath,
                                 const std::string& title, const std::vector<std::string>& families,
                                 const std::vector<TradePoint>& points) {
    auto quoted = [](const std::string& s) {
        std::string q = "'";
        for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
        return q + "'";
    };
    double tMin = INFINITY, tMax = 0, eMin = INFINITY, eMax = 0;
    for (const TradePoint& p : points) {
        tMin = std::min(tMin, p.seconds);
        tMax = std::max(tMax, p.seconds);
        eMin = std::min(eMin, p.rmse);
        eMax = std::max(eMax, p.rmse);
    }
    std::string g;
    g += "set terminal pngcairo size 1100,760 font 'sans,10'\n";
    g += "set output " + quoted(pngPath) + "\n";
    g += "set title " + quoted(title) + " noenhanced\n";
    g += "set logscale xy\n";
    if (!points.empty() && tMin > 0 && eMin > 0) {
        g += "set xrange [" + FormatNumber("%.6g", tMin / 1.5) + ":" +
             FormatNumber("%.6g", tMax * 6) + "]\n";
        g += "set yrange [" + FormatNumber("%.6g", eMin / 1.4) + ":" +
             FormatNumber("%.6g", eMax * 1.4) + "]\n";
    }
    g += "set xlabel 'wall time per frame (s, log)'\n";
    g += "set ylabel 'RMSE against the reference (linear RGB, log)'\n";
    g += "set grid xtics ytics mxtics mytics lc rgb '#e4e4e4'\n";
    g += "set key top right noenhanced box opaque\n";
    g += "plot ";
    for (size_t i = 0; i < families.size(); ++i) {
        g += quoted(dataPath) + " index " + std::to_string(i) +
             " using 1:2 with points pt 7 ps 1.0 title " + quoted(families[i]) + ", \\\n     ";
    }
    const std::string front = std::to_string(families.size());
    g += quoted(dataPath) + " index " + front +
         " using 1:2 with lines lw 2 lc rgb '#222222' title 'Pareto front', \\\n     ";
    g += quoted(dataPath) + " index " + front +
         " using 1:2:3 with labels left offset 0.9,0.35 font ',8' noenhanced notitle\n";
    return g;
}

}  // namespace rayfarm::cli
