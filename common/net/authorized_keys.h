#pragma once

#include <sys/types.h>

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>

#include "common/net/curve_key.h"
#include "common/util/status.h"

namespace rayfarm::net {

// The allow-list of CURVE clients: a directory of NAME.pub files, one public key each. NAME
// (the file's stem) is how the coordinator knows that peer from then on. The directory is
// read again before every decision, so adding a file admits a key and removing it revokes the
// key for its next connection, with no restart and no signal (and, through AdmittedNow, which
// the coordinator calls every few seconds, for the connections it already has). Hidden files
// and files not ending in .pub are not keys; a file that is not a valid key is logged once
// (until it changes) and admits nobody.
//
// Not thread-safe: its owner (ZapAuthenticator) serialises the calls.
class AuthorizedKeys {
public:
    // The directory holds at most this many .pub files; more are ignored, with a warning.
    static constexpr size_t kMaxKeyFiles = 4096;
    // A NAME is at most this long and made of letters, digits and . _ - @ + only, so that it
    // is safe to log and to hand on as a ZAP User-Id.
    static constexpr size_t kMaxNameLength = 64;

    // Error when `directory` cannot be listed now (a missing allow-list is a setup mistake,
    // not an empty list).
    static Expected<AuthorizedKeys> Open(const std::string& directory);

    // Reads the directory again, then says whose key this is: its NAME, or nullopt when no
    // file holds it. Only files whose size, times or inode changed since the last call are
    // read again: a call costs one listing and one stat per file. When the directory has
    // become unreadable nobody is authorised, and that is logged once.
    std::optional<std::string> Authorize(const CurveKey& key);

    // Reads the directory again, as Authorize does, and returns every key it admits now (Z85)
    // with its NAME: what a connection admitted earlier is checked against, so that removing
    // a file can revoke the connections its key already has.
    std::unordered_map<std::string, std::string> AdmittedNow();

    size_t size() const { return nameByKey_.size(); }  // keys allowed after the last reading
    const std::string& directory() const { return directory_; }

private:
    explicit AuthorizedKeys(std::string directory) : directory_(std::move(directory)) {}

    // What a file was when last read: a file is read again only when this changes.
    struct FileIdentity {
        dev_t device = 0;
        ino_t inode = 0;
        off_t size = 0;
        int64_t modifiedNanoseconds = 0;
        int64_t changedNanoseconds = 0;
        bool operator==(const FileIdentity&) const = default;
    };
    struct KeyFile {
        FileIdentity identity;
        std::optional<CurveKey> key;  // empty: the file is not a valid key (already logged)
    };

    // Refresh, failing closed: when the directory cannot be listed, nobody is admitted.
    void RefreshOrForgetAll();
    // Lists the directory and re-reads what changed; error when it cannot be listed.
    Status Refresh();
    // The NAME a directory entry would give its key: nullopt for hidden files and files
    // that are not NAME.pub.
    static std::optional<std::string> KeyName(const std::string& fileName);
    void WarnTooManyFiles();  // once, until the directory holds few enough again
    // Reads the key file `path` again when its identity changed since the last reading; true
    // when it did.
    bool ReadIfChanged(const std::string& name, const std::string& path,
                       const FileIdentity& identity);
    // Drops the files no longer listed (their keys are revoked); true when any was.
    bool ForgetRemoved(const std::set<std::string>& seen);
    void RebuildIndex();

    std::string directory_;
    std::map<std::string, KeyFile> files_;                    // by NAME, in name order
    std::unordered_map<std::string, std::string> nameByKey_;  // Z85 key -> NAME
    std::string lastListingError_;  // logged once until the listing works again
    bool warnedTooManyFiles_ = false;
};

}  // namespace rayfarm::net
