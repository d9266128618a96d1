// TileBook and time: the farm's pace (the median deal-to-result time), the backup of a
// straggling copy, and the deadlines past which a copy is given up.
#include "coordinator/tile_book.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/util/log.h"

namespace rayfarm::coordinator {

Status TileBook::ExpireDeadlines() {
    if (rules_.tileTimeoutSeconds > 0) return ExpireAtTimeout();
    ExpireAtDefaultDeadline();
    return Status::Ok();
}

Status TileBook::ExpireAtTimeout() {
    const auto now = now_();
    for (int index = 0; index < tileCount(); ++index) {
        Tile& tile = tiles_[size_t(index)];
        if (tile.stage != Stage::kOut && tile.stage != Stage::kChecking) continue;
        std::vector<Copy> expired;
        std::erase_if(tile.copies, [&](const Copy& c) {
            const bool late = net::SecondsBetween(c.dealt, now) > rules_.tileTimeoutSeconds;
            if (late) expired.push_back(c);
            return late;
        });
        for (const Copy& copy : expired) {
            char message[96];
            std::snprintf(message, sizeof message, "no result within the %g s tile deadline",
                          rules_.tileTimeoutSeconds);
            ++counters_.tilesTimedOut;
            spdlog::warn("farm: render {}: worker {}: tile {} attempt {}: {}",
                         farm::ShortRenderId(renderId_), NameOf(copy.peer), index, copy.attempt,
                         message);
            Cancel(index, copy, "past its deadline");
            RAYFARM_RETURN_IF_ERROR(RecordFailure(index, copy.peer, message, true));
        }
    }
    return Status::Ok();
}

void TileBook::ExpireAtDefaultDeadline() {
    const auto now = now_();
    for (int index = 0; index < tileCount(); ++index) {
        Tile& tile = tiles_[size_t(index)];
        if (tile.stage != Stage::kOut && tile.stage != Stage::kChecking) continue;
        const double deadline = DefaultDeadlineSeconds(tile);
        std::vector<Copy> expired;
        std::erase_if(tile.copies, [&](const Copy& c) {
            const bool late = net::SecondsBetween(c.dealt, now) > deadline;
            if (late) expired.push_back(c);
            return late;
        });
        if (expired.empty()) continue;
        ++tile.expiries;
        // Measured against the farm's own pace only once it has one.
        const bool measured = !latencies_.empty();
        for (const Copy& copy : expired) {
            ++counters_.tilesTimedOut;
            spdlog::warn(
                "farm: render {}: worker {}: tile {} attempt {}: no result within the "
                "{:.1f} s default deadline; dealt again",
                farm::ShortRenderId(renderId_), NameOf(copy.peer), index, copy.attempt, deadline);
            Cancel(index, copy, "past the default deadline");
            if (measured) Strike(copy.peer);
        }
        if (tile.copies.empty()) Redeal(index);
    }
}

double TileBook::DefaultDeadlineSeconds(const Tile& tile) {
    const double base = std::max(rules_.defaultDeadlineFloorSeconds,
                                 rules_.defaultDeadlineMedianMultiple * MedianLatency());
    return std::ldexp(base, std::min(tile.expiries, 30));
}

double TileBook::MedianLatency() {
    if (!latencies_.empty() && latencies_.size() != medianOf_) {
        std::vector<double> sorted = latencies_;
        auto middle = sorted.begin() + std::ptrdiff_t(sorted.size() / 2);
        std::nth_element(sorted.begin(), middle, sorted.end());
        medianLatency_ = *middle;
        medianOf_ = latencies_.size();
    }
    return medianLatency_;
}

double TileBook::BackupThresholdSeconds() {
    return std::max(rules_.speculateAfterSeconds, rules_.speculateMedianMultiple * MedianLatency());
}

int TileBook::OldestStraggler(const std::string& peer, double threshold) const {
    // The oldest lone copy is the likeliest to be stuck, and holds up the end the longest.
    const auto now = now_();
    int oldest = -1;
    double oldestAge = threshold;
    for (int index = 0; index < tileCount(); ++index) {
        const Tile& t = tiles_[size_t(index)];
        if (t.stage != Stage::kOut || t.copies.size() != 1 || t.copies[0].peer == peer) continue;
        const double age = net::SecondsBetween(t.copies[0].dealt, now);
        if (age >= oldestAge) {
            oldest = index;
            oldestAge = age;
        }
    }
    return oldest;
}

int TileBook::BackupFor(const std::string& peer) {
    if (!rules_.speculate) return -1;
    return OldestStraggler(peer, BackupThresholdSeconds());
}

}  // namespace rayfarm::coordinator
