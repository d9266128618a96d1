#include "cli/cli_progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace rayfarm::cli {

ProgressReporter::ProgressReporter(bool enabled)
    : enabled_(enabled), terminal_(isatty(STDERR_FILENO) != 0) {}

std::string FormatDuration(double seconds) {
    char text[64];
    if (!std::isfinite(seconds) || seconds < 0) return "?";
    if (seconds < 60) {
        std::snprintf(text, sizeof text, "%.1f s", seconds);
    } else if (seconds < 3600) {
        std::snprintf(text, sizeof text, "%d min %02d s", int(seconds) / 60, int(seconds) % 60);
    } else {
        std::snprintf(text, sizeof text, "%d h %02d min", int(seconds) / 3600,
                      (int(seconds) / 60) % 60);
    }
    return text;
}

void ProgressReporter::Update(int done, int total, const std::string& detail) {
    if (!enabled_ || total <= 0) return;
    const double elapsed = clock_.Seconds();
    const double fraction = double(done) / total;
    const double eta = done > 0 ? elapsed * (1.0 - fraction) / fraction : NAN;
    if (terminal_) {
        constexpr int kWidth = 30;
        const int filled = int(fraction * kWidth);
        std::string bar(size_t(filled), '#');
        bar.append(size_t(kWidth - filled), '.');
        std::fprintf(stderr, "\r[%s] %d/%d tiles  %s  ETA %s%s%s\x1b[K", bar.c_str(), done, total,
                     FormatDuration(elapsed).c_str(), done > 0 ? FormatDuration(eta).c_str() : "?",
                     detail.empty() ? "" : "  ", detail.c_str());
        std::fflush(stderr);
        drawn_ = true;
        return;
    }
    const int decile = int(fraction * 10);
    if (decile == lastDecile_) return;
    lastDecile_ = decile;
    std::fprintf(stderr, "progress: %d/%d tiles (%d%%), %s elapsed, ETA %s%s%s\n", done, total,
                 int(fraction * 100), FormatDuration(elapsed).c_str(),
                 done > 0 ? FormatDuration(eta).c_str() : "?", detail.empty() ? "" : ", ",
                 detail.c_str());
}

void ProgressReporter::Finish() {
    if (enabled_ && terminal_ && drawn_) std::fputc('\n', stderr);
    drawn_ = false;
}

}  // namespace rayfarm::cli
