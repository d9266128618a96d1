#include "coordinator/credit_ledger.h"

#include <algorithm>

#include "common/util/check.h"

namespace rayfarm::coordinator {

void CreditLedger::Join(const std::string& peer) { workers_.insert_or_assign(peer, Account{}); }

void CreditLedger::Leave(const std::string& peer) { workers_.erase(peer); }

bool CreditLedger::Credit(const std::string& peer, int count, int inFlight) {
    Account* account = Find(peer);
    if (!account || count < 0 || count > kMaxCreditRequest) return false;
    const int room = kMaxWorkerCredits - account->credits - inFlight - int(account->owed.size());
    account->credits += std::clamp(count, 0, std::max(0, room));
    account->maxCredits = std::max(account->maxCredits, account->credits);
    return true;
}

void CreditLedger::Spend(const std::string& peer) {
    Account* account = Find(peer);
    RAYFARM_CHECK(account && account->credits > 0);
    account->credits -= 1;
}

void CreditLedger::Owe(const std::string& peer, const farm::TileKey& key) {
    if (Account* account = Find(peer)) account->owed.push_back(key);
}

void CreditLedger::Repay(const std::string& peer, const farm::TileKey& key, bool held) {
    Account* account = Find(peer);
    if (!account) return;
    const auto owed = std::find(account->owed.begin(), account->owed.end(), key);
    const bool wasOwed = owed != account->owed.end();
    if (wasOwed) account->owed.erase(owed);
    if (held || wasOwed) {
        account->credits = std::min(account->credits + 1, std::max(1, account->maxCredits));
    }
}

int CreditLedger::Credits(const std::string& peer) const {
    auto it = workers_.find(peer);
    return it == workers_.end() ? 0 : it->second.credits;
}

int CreditLedger::Owed(const std::string& peer) const {
    auto it = workers_.find(peer);
    return it == workers_.end() ? 0 : int(it->second.owed.size());
}

int CreditLedger::ReadyWorkers() const {
    return int(std::count_if(workers_.begin(), workers_.end(),
                             [](const auto& entry) { return entry.second.maxCredits > 0; }));
}

std::string CreditLedger::Richest(const std::function<bool(const std::string&)>& eligible) const {
    const Account* best = nullptr;
    std::string bestPeer;
    for (const auto& [peer, account] : workers_) {
        if (account.credits <= 0 || (best && account.credits <= best->credits)) continue;
        if (!eligible(peer)) continue;
        best = &account;
        bestPeer = peer;
    }
    return bestPeer;
}

CreditLedger::Account* CreditLedger::Find(const std::string& peer) {
    auto it = workers_.find(peer);
    return it == workers_.end() ? nullptr : &it->second;
}

}  // namespace rayfarm::coordinator
