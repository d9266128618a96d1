#include "trade/plot.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "trade/format_number.h"
#include "trade/pareto_front.h"

namespace rayfarm::trade {
namespace {

// A gnuplot string literal: single quotes, a quote inside doubled.
std::string Quoted(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
    return q + "'";
}

// Log axes from a little below the least to a little above the most; the time axis leaves room
// on the right for the front's labels. Nothing when a value is not positive (log of it fails).
std::string Ranges(const std::vector<TradePoint>& points) {
    double tMin = INFINITY, tMax = 0, eMin = INFINITY, eMax = 0;
    for (const TradePoint& p : points) {
        tMin = std::min(tMin, p.seconds);
        tMax = std::max(tMax, p.seconds);
        eMin = std::min(eMin, p.rmse);
        eMax = std::max(eMax, p.rmse);
    }
    if (points.empty() || tMin <= 0 || eMin <= 0) return "";
    return "set xrange [" + FormatNumber("%.6g", tMin / 1.5) + ":" +
           FormatNumber("%.6g", tMax * 6) + "]\n" + "set yrange [" +
           FormatNumber("%.6g", eMin / 1.4) + ":" + FormatNumber("%.6g", eMax * 1.4) + "]\n";
}

// Looks for an executable `name` on PATH.
bool OnPath(const std::string& name) {
    const char* path = std::getenv("PATH");
    if (!path) return false;
    std::stringstream folders(path);
    std::string folder;
    while (std::getline(folders, folder, ':')) {
        if (folder.empty()) continue;
        const std::filesystem::path candidate = std::filesystem::path(folder) / name;
        if (::access(candidate.c_str(), X_OK) == 0) return true;
    }
    return false;
}

}  // namespace

std::string GnuplotData(const std::vector<TradePoint>& points,
                        const std::vector<std::string>& families) {
    std::string data;
    for (const std::string& family : families) {
        data += "# " + family + "\n";
        for (const TradePoint& p : points) {
            if (p.family != family) continue;
            data += FormatNumber("%.6g", p.seconds) + " " + FormatNumber("%.6g", p.rmse) + " \"" +
                    ShortLabel(p.settings) + "\"\n";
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

std::string GnuplotScript(const std::string& dataPath, const std::string& pngPath,
                          const std::string& title, const std::vector<std::string>& families,
                          const std::vector<TradePoint>& points) {
    std::string g;
    g += "set terminal pngcairo size 1100,760 font 'sans,10'\n";
    g += "set output " + Quoted(pngPath) + "\n";
    g += "set title " + Quoted(title) + " noenhanced\n";
    g += "set logscale xy\n";
    g += Ranges(points);
    g += "set xlabel 'wall time per frame (s, log)'\n";
    g += "set ylabel 'RMSE against the reference (linear RGB, log)'\n";
    g += "set grid xtics ytics mxtics mytics lc rgb '#e4e4e4'\n";
    g += "set key top right noenhanced box opaque\n";
    g += "plot ";
    for (size_t i = 0; i < families.size(); ++i) {
        g += Quoted(dataPath) + " index " + std::to_string(i) +
             " using 1:2 with points pt 7 ps 1.0 title " + Quoted(families[i]) + ", \\\n     ";
    }
    const std::string front = std::to_string(families.size());
    g += Quoted(dataPath) + " index " + front +
         " using 1:2 with lines lw 2 lc rgb '#222222' title 'Pareto front', \\\n     ";
    g += Quoted(dataPath) + " index " + front +
         " using 1:2:3 with labels left offset 0.9,0.35 font ',8' noenhanced notitle\n";
    return g;
}

Status RunGnuplot(const std::string& scriptPath) {
    if (!OnPath("gnuplot")) {
        return Status::Error(
            "gnuplot is not installed (Debian: apt-get install gnuplot-nox); "
            "the CSV and the gnuplot script were written, the PNG was not");
    }
    const pid_t child = ::fork();
    if (child < 0) return Status::Error("cannot start gnuplot");
    if (child == 0) {
        ::execlp("gnuplot", "gnuplot", scriptPath.c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
    }
    int status = 0;
    if (::waitpid(child, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        return Status::Error("gnuplot failed on " + scriptPath);
    }
    return Status::Ok();
}

}  // namespace rayfarm::trade
