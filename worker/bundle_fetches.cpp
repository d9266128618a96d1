#include "worker/bundle_fetches.h"

#include <algorithm>

namespace rayfarm::worker {

bool BundleFetches::Park(const proto::TileJob& job) {
    std::vector<proto::TileJob>& jobs = waiting_[job.bundle_hash()];
    const bool first = jobs.empty();
    jobs.push_back(job);
    return first;
}

std::optional<std::vector<proto::TileJob>> BundleFetches::TakeArrived(const std::string& hash) {
    auto waiting = waiting_.find(hash);
    if (waiting == waiting_.end()) return std::nullopt;
    std::vector<proto::TileJob> jobs = std::move(waiting->second);
    waiting_.erase(waiting);
    return jobs;
}

bool BundleFetches::Cancel(const farm::TileKey& key) {
    for (auto& [hash, jobs] : waiting_) {
        auto it = std::find_if(jobs.begin(), jobs.end(), [&](const proto::TileJob& job) {
            return farm::FromProto(job.key()) == key;
        });
        if (it != jobs.end()) {
            jobs.erase(it);
            return true;
        }
    }
    return false;
}

}  // namespace rayfarm::worker
