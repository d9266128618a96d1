#pragma once

#include <string>

#include "common/util/stopwatch.h"

namespace rayfarm::cli {

// Reports render progress on stderr: a bar redrawn in place on a terminal, a plain line per
// tenth of the work otherwise (logs and CI stay readable).
class ProgressReporter {
public:
    explicit ProgressReporter(bool enabled);

    // `detail` is appended as is (e.g. workers alive and their rates).
    void Update(int done, int total, const std::string& detail = "");
    // Ends the bar's line.
    void Finish();

private:
    bool enabled_;
    bool terminal_;
    int lastDecile_ = -1;
    bool drawn_ = false;
    util::Stopwatch clock_;
};

// "1.2 s", "3 min 20 s", "1 h 05 min".
std::string FormatDuration(double seconds);

}  // namespace rayfarm::cli
