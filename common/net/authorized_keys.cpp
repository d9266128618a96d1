#include "common/net/authorized_keys.h"

#include <sys/stat.h>

#include <filesystem>
#include <set>
#include <system_error>

#include "common/net/curve_key_files.h"
#include "common/util/log.h"

namespace rayfarm::net {

namespace {

namespace fs = std::filesystem;

constexpr std::string_view kPublicKeySuffix = ".pub";

int64_t Nanoseconds(const struct timespec& time) {
    return static_cast<int64_t>(time.tv_sec) * 1'000'000'000 + time.tv_nsec;
}

bool IsNameCharacter(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-' || c == '@' || c == '+';
}

bool IsUsableName(const std::string& name) {
    if (name.empty() || name.size() > AuthorizedKeys::kMaxNameLength) return false;
    for (char c : name) {
        if (!IsNameCharacter(c)) return false;
    }
    return true;
}

}  // namespace

Expected<AuthorizedKeys> AuthorizedKeys::Open(const std::string& directory) {
    AuthorizedKeys keys(directory);
    Status listed = keys.Refresh();
    if (!listed.ok()) return listed;
    return keys;
}

std::optional<std::string> AuthorizedKeys::Authorize(const CurveKey& key) {
    RefreshOrForgetAll();
    auto found = nameByKey_.find(key.z85());
    if (found == nameByKey_.end()) return std::nullopt;
    return found->second;
}

std::unordered_map<std::string, std::string> AuthorizedKeys::AdmittedNow() {
    RefreshOrForgetAll();
    return nameByKey_;
}

void AuthorizedKeys::RefreshOrForgetAll() {
    Status listed = Refresh();
    if (listed.ok()) {
        lastListingError_.clear();
        return;
    }
    // Fail closed: what the directory said before is no longer known to be true.
    if (listed.message() != lastListingError_) {
        spdlog::error("authorized workers: {}; refusing every worker until it can be read",
                      listed.message());
        lastListingError_ = listed.message();
    }
    files_.clear();
    nameByKey_.clear();
}

Status AuthorizedKeys::Refresh() {
    std::set<std::string> seen;
    bool changed = false;
    size_t considered = 0;
    std::error_code error;
    // The error_code forms throughout: a directory that vanishes mid-listing is an answer, not
    // an exception.
    for (fs::directory_iterator it(directory_, error); !error && it != fs::directory_iterator();
         it.increment(error)) {
        const fs::directory_entry& entry = *it;
        const std::optional<std::string> name = KeyName(entry.path().filename().string());
        if (!name) continue;
        if (++considered > kMaxKeyFiles) {
            WarnTooManyFiles();
            break;
        }
        const std::string path = entry.path().string();
        struct stat info {};
        // stat, not lstat: a Kubernetes Secret volume holds its files behind symbolic links.
        if (::stat(path.c_str(), &info) != 0) continue;  // gone since the listing
        const FileIdentity identity{info.st_dev, info.st_ino, info.st_size,
                                    Nanoseconds(info.st_mtim), Nanoseconds(info.st_ctim)};
        seen.insert(*name);
        changed = ReadIfChanged(*name, path, identity) || changed;
    }
    if (error) {
        return Status::Error("cannot list the allow-list directory " + directory_ + ": " +
                             error.message());
    }
    if (considered <= kMaxKeyFiles) warnedTooManyFiles_ = false;
    changed = ForgetRemoved(seen) || changed;
    if (changed) RebuildIndex();
    return Status::Ok();
}

std::optional<std::string> AuthorizedKeys::KeyName(const std::string& fileName) {
    if (fileName.empty() || fileName[0] == '.') return std::nullopt;  // hidden (and ..data)
    if (fileName.size() <= kPublicKeySuffix.size() || !fileName.ends_with(kPublicKeySuffix)) {
        return std::nullopt;
    }
    return fileName.substr(0, fileName.size() - kPublicKeySuffix.size());
}

void AuthorizedKeys::WarnTooManyFiles() {
    if (warnedTooManyFiles_) return;
    spdlog::warn("authorized workers: {} holds more than {} .pub files; the rest are ignored",
                 directory_, kMaxKeyFiles);
    warnedTooManyFiles_ = true;
}

bool AuthorizedKeys::ReadIfChanged(const std::string& name, const std::string& path,
                                   const FileIdentity& identity) {
    auto known = files_.find(name);
    if (known != files_.end() && known->second.identity == identity) return false;
    KeyFile file{identity, std::nullopt};
    if (!IsUsableName(name)) {
        spdlog::warn(
            "authorized workers: {} is ignored: a key's name is 1 to {} letters, "
            "digits or . _ - @ +",
            path, kMaxNameLength);
    } else if (Expected<CurveKey> key = ReadPublicKeyFile(path); !key) {
        spdlog::warn("authorized workers: ignored: {}", key.status().message());
    } else {
        file.key = *key;
    }
    files_[name] = std::move(file);
    return true;
}

bool AuthorizedKeys::ForgetRemoved(const std::set<std::string>& seen) {
    bool changed = false;
    for (auto it = files_.begin(); it != files_.end();) {
        if (seen.count(it->first) != 0) {
            ++it;
            continue;
        }
        if (it->second.key) {
            spdlog::info("authorized workers: {}{} was removed: key {} is revoked", it->first,
                         kPublicKeySuffix, it->second.key->Abbreviated());
        }
        it = files_.erase(it);
        changed = true;
    }
    return changed;
}

void AuthorizedKeys::RebuildIndex() {
    nameByKey_.clear();
    for (const auto& [name, file] : files_) {  // name order: the first name of a key wins
        if (!file.key) continue;
        auto [existing, inserted] = nameByKey_.emplace(file.key->z85(), name);
        if (!inserted) {
            spdlog::warn(
                "authorized workers: {}{} holds the same key as {}{}; the worker is "
                "known as {}",
                name, kPublicKeySuffix, existing->second, kPublicKeySuffix, existing->second);
        }
    }
}

}  // namespace rayfarm::net
