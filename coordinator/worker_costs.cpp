#include "coordinator/worker_costs.h"

#include <algorithm>

namespace rayfarm::coordinator {

void WorkerCosts::NoteResult(double sinceJoined, double tileSeconds) {
    if (results_ == 0) {
        firstArrival_ = sinceJoined;
        firstTileSeconds_ = tileSeconds;
    } else {
        laterTileSeconds_ += tileSeconds;
    }
    lastArrival_ = std::max(lastArrival_, sinceJoined);
    ++results_;
}

double WorkerCosts::JoinSeconds() const {
    if (results_ == 0) return -1;
    return std::max(0.0, firstArrival_ - firstTileSeconds_);
}

double WorkerCosts::OverheadSecondsPerTile(int threads) const {
    if (results_ < 2) return -1;
    const double capacity = double(std::max(1, threads)) * (lastArrival_ - firstArrival_);
    return std::max(0.0, (capacity - laterTileSeconds_) / double(results_ - 1));
}

}  // namespace rayfarm::coordinator
