#include <chrono>

#include "common/net/curve_key.h"
#include "common/util/log.h"
#include "coordinator/farm_coordinator.h"
#include "coordinator/reload_signal.h"

// Revoking the connections a removed key file leaves behind. The authenticator refuses a key
// at its next handshake, but libzmq never asks it again about a connection it already
// admitted; so the broker reads the allow-list again itself, every few seconds and on
// SIGHUP, and stops hearing every worker whose key is gone.

namespace rayfarm::coordinator {
namespace {

// Revoked connections remembered at most; beyond, the oldest-sorting one is forgotten (it
// then counts as an unknown peer and must say hello again, and is revoked again at the next
// check when its key is still gone).
constexpr size_t kMaxRevokedPeers = 4096;

// The start of a public key, as the authenticator logs it.
std::string KeyForLog(const std::string& z85) {
    Expected<net::CurveKey> key = net::CurveKey::FromZ85(z85);
    return key ? key->Abbreviated() : "?";
}

}  // namespace

void Coordinator::CheckRevocations(net::Clock::time_point now) {
    if (!authenticator_) return;
    const bool signalled = ReloadSignal::Take();
    if (!signalled && now < nextAllowListCheck_) return;
    nextAllowListCheck_ =
        now + std::chrono::duration_cast<net::Clock::duration>(
                  std::chrono::duration<double>(std::max(0.05, options_.allowListCheckSeconds)));
    if (signalled) {
        spdlog::info("farm: render {}: SIGHUP: reading the authorized workers in {} again", Short(),
                     options_.authorizedWorkersDir);
    }
    const std::unordered_map<std::string, std::string> admitted = authenticator_->AdmittedNow();
    std::vector<WorkerConnection*> revoked;
    for (auto& [peer, w] : workers_) {
        if (w.key.empty()) continue;  // not a CURVE connection: nothing to revoke
        auto found = admitted.find(w.key);
        if (found == admitted.end() || found->second != w.keyName) revoked.push_back(&w);
    }
    for (WorkerConnection* w : revoked) {
        spdlog::warn(
            "farm: render {}: revoked worker {} (key {}): its key is no longer in {}; {} tiles "
            "go back to the queue and nothing more it sends is read",
            Short(), w->stats.id, KeyForLog(w->key), options_.authorizedWorkersDir,
            board_.InFlight(w->peer));
        if (revokedPeers_.size() >= kMaxRevokedPeers) revokedPeers_.erase(revokedPeers_.begin());
        revokedPeers_.insert(w->peer);
        revoked_.push_back(w->stats.id);
        Retire(*w, "revoked");
    }
}

}  // namespace rayfarm::coordinator
