#pragma once

// `rayfarm trade SCENE` (docs/trade.md): what each quality setting costs in time and buys in
// accuracy. A reference is rendered once (or read from its cache), every setting of a sweep is
// rendered and measured against it, and the results go to a CSV, a gnuplot plot with the Pareto
// front, and the terminal.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "trade/reference_cache.h"

namespace rayfarm::trade {

// Everything a study is asked to do; `rayfarm trade`'s flags fill it.
struct StudyOptions {
    std::string scene;                 // the scene file (.sdl or .nff)
    std::string out = "out/trade";     // folder of the reference cache, CSV, data, script and PNG
    double budget = 600;               // seconds for the sweep, the reference not included
    std::optional<double> targetPsnr;  // name the cheapest setting reaching it
    int width = 320, height = 240;
    int repeats = 1;  // renders per setting; the time is their median
    int threads = 0;  // 0: every core
    uint64_t seed = 0;
    ReferenceQuality reference;
    int maxSpp = 8;  // largest N of the NxN camera samples swept
    // Only these curves of the sweep (sweep_plan.h kCurves, e.g. "spp", "adaptive"); empty: all.
    std::vector<std::string> curves;
    bool quiet = false;  // print only the front and the answer
};

// How a study ended; `rayfarm trade` maps it to the exit codes every verb shares
// (cli/exit_codes.h: 0, 1 for a missed target, 3 for bad input, 4 for a failed file).
enum class StudyEnd : int {
    kDone = 0,
    kFailed = 1,        // a file could not be written or read back, or gnuplot failed
    kBadInput = 2,      // the scene does not load, or the output folder cannot be made
    kTargetMissed = 3,  // no setting measured reaches the target PSNR
};

// Runs the study; progress, the front and the answer go to stdout, errors to stderr.
StudyEnd RunStudy(const StudyOptions& options);

}  // namespace rayfarm::trade
