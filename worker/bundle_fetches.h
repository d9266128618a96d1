#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "proto/rayfarm.pb.h"
#include "worker/job.h"

namespace rayfarm::worker {

// Tile jobs parked until the scene bundle they name arrives from the coordinator, by bundle
// hash. Used by the connection thread only; a lost connection forgets them all.
class BundleFetches {
public:
    // Parks `job`. True when no job waits for its bundle yet: the caller asks the coordinator
    // for it (once, however many jobs then pile up behind the request).
    bool Park(const proto::TileJob& job);
    // The bundle `hash` arrived: the jobs that waited for it, in arrival order, no longer
    // parked. nullopt when it was never asked for.
    std::optional<std::vector<proto::TileJob>> TakeArrived(const std::string& hash);
    // Forgets a parked copy; true when it was parked. The request stays asked: its bundle is
    // still welcome when it arrives.
    bool Cancel(const farm::TileKey& key);
    void Clear() { waiting_.clear(); }

private:
    std::map<std::string, std::vector<proto::TileJob>> waiting_;
};

}  // namespace rayfarm::worker
