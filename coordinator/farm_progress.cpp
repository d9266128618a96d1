#include "coordinator/farm_progress.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "common/util/log.h"

namespace rayfarm::coordinator {
namespace {

std::string Format(const char* format, double a) {
    char text[64];
    std::snprintf(text, sizeof text, format, a);
    return text;
}

std::string Duration(double seconds) {
    if (!std::isfinite(seconds)) return "?";
    const long s = std::lround(seconds);
    if (s < 60) return std::to_string(s) + "s";
    if (s < 3600) return std::to_string(s / 60) + "m" + std::to_string(s % 60) + "s";
    return std::to_string(s / 3600) + "h" + std::to_string((s % 3600) / 60) + "m";
}

}  // namespace

std::string FormatProgress(const FarmProgress& p, size_t width) {
    const int total = std::max(1, p.tileCount);
    const double fraction = double(p.tilesDone) / total;
    constexpr int kBar = 20;
    const int filled = int(fraction * kBar);
    std::string line =
        "[" + std::string(size_t(filled), '#') + std::string(size_t(kBar - filled), '-') + "] ";
    line += std::to_string(p.tilesDone) + "/" + std::to_string(p.tileCount) + " tiles " +
            std::to_string(int(fraction * 100)) + "%  ";
    line += std::to_string(p.workersAlive) + (p.workersAlive == 1 ? " worker" : " workers");
    if (p.elapsedSeconds > 0 && p.tilesDone > 0) {
        const double rate = p.tilesDone / p.elapsedSeconds;
        line += "  " + Format("%.1f", rate) + " tiles/s";
        if (p.tilesDone < p.tileCount) {
            line += "  ETA " + Duration((p.tileCount - p.tilesDone) / rate);
        }
    }
    std::string perWorker;
    for (const WorkerStats& w : p.workers) {
        perWorker +=
            (perWorker.empty() ? "" : ", ") + w.id + " " + Format("%.1f", w.tilesPerSecond) + "/s";
    }
    if (!perWorker.empty()) {
        std::string tail = "  (" + perWorker + ")";
        if (line.size() + tail.size() > width && width > line.size() + 5) {
            tail = tail.substr(0, width - line.size() - 4) + "...)";
        }
        if (line.size() + tail.size() <= width) line += tail;
    }
    // A line wider than the terminal would wrap and break the in-place redraw.
    if (line.size() > width) line.resize(width);
    return line;
}

ProgressPrinter::ProgressPrinter(bool enabled, std::FILE* out)
    : enabled_(enabled), tty_(isatty(fileno(out)) != 0), out_(out) {}

void ProgressPrinter::Update(const FarmProgress& progress) {
    if (!enabled_) return;
    if (tty_) {
        winsize size{};
        size_t width = 100;
        if (ioctl(fileno(out_), TIOCGWINSZ, &size) == 0 && size.ws_col > 20) {
            width = size.ws_col - 1;
        }
        std::fprintf(out_, "\r\033[K%s", FormatProgress(progress, width).c_str());
        std::fflush(out_);
        drawn_ = true;
    } else if (sinceLine_.Seconds() >= 5.0 && progress.tilesDone != lastDone_) {
        std::fprintf(out_, "farm: %s\n", FormatProgress(progress, 1000).c_str());
        std::fflush(out_);
        sinceLine_.Restart();
        lastDone_ = progress.tilesDone;
    }
}

void ProgressPrinter::Finish(const FarmProgress& progress) {
    if (!enabled_) return;
    if (tty_) {
        if (drawn_) std::fprintf(out_, "\r\033[K");
        std::fprintf(out_, "%s\n", FormatProgress(progress, 1000).c_str());
    } else {
        std::fprintf(out_, "farm: %s\n", FormatProgress(progress, 1000).c_str());
    }
    std::fflush(out_);
}

void WritePreview(const std::string& path, const image::Image& preview, const std::string& note) {
    // The temporary name keeps the extension: it picks the format.
    const std::filesystem::path target(path);
    const std::filesystem::path temp =
        target.parent_path() /
        ("." + target.filename().string() + ".partial" + target.extension().string());
    image::WriteOptions write;
    write.metadata["rayfarm:preview"] = note;
    Status status = image::WriteImage(temp.string(), preview, write);
    std::error_code error;
    if (status.ok()) std::filesystem::rename(temp, target, error);
    if (!status.ok() || error) {
        spdlog::warn("farm: preview {}: {}", path,
                     status.ok() ? error.message() : status.message());
    }
}

}  // namespace rayfarm::coordinator
