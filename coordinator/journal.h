#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/util/status.h"

namespace rayfarm::coordinator {

// A farm render's journal: what lets `rayfarm render … --resume` continue after the
// coordinator died. It is an append-only file of checksummed records. The first record says
// which render the journal belongs to (the scene's content hash and the settings, as bytes the
// caller chooses); every later record is one accepted tile result, as the caller encoded it.
//
// Durability: each record goes to the kernel in one write(2) as it is appended, so a kill -9
// loses nothing already appended; fdatasync(2) runs at most once a `syncInterval`, so a power
// failure loses at most that much. A crash in the middle of a write leaves a torn last record:
// the reader detects it by its length and checksum and drops it, and every record after the
// first bad one is dropped too (nothing past damage is trusted).
//
// The format (all integers little-endian):
//   "RAYFARMJ" (8 bytes), version (u32)
//   then records: payload length (u32), CRC-32 of the length's 4 bytes and the payload (u32),
//   payload bytes. Record 0 is the header; a payload is at most kMaxRecordBytes.

// Version 2: a farm render's records became tagged (a tile, or a tile taken back out).
inline constexpr uint32_t kJournalVersion = 2;
// The largest record written or read: a tile result as large as the wire carries
// (net::kMaxMessageBytes). A damaged length can make the reader allocate no more than this,
// and never more than the file still holds.
inline constexpr uint32_t kMaxJournalRecordBytes = 1u << 30;

struct JournalHeader {
    std::string sceneHash;  // content hash of every byte the scene read
    std::string settings;   // the render settings, encoded by the caller
    bool operator==(const JournalHeader&) const = default;
};

struct JournalContents {
    JournalHeader header;
    std::vector<std::string> records;  // the tile results, in the order they were appended
    uint64_t validBytes = 0;           // the file's length up to the end of the last good record
    uint64_t droppedBytes = 0;         // bytes after it (a torn or damaged tail), ignored
};

// Reads a journal. Errors (the file cannot be read, is not a journal, is of another version,
// or its header record is damaged) name the file; a damaged tail is not an error but is
// counted in droppedBytes.
Expected<JournalContents> ReadJournal(const std::string& path);

class JournalWriter {
public:
    // Starts a new journal at `path`, replacing any file there, and syncs the header to disk.
    static Expected<JournalWriter> Create(const std::string& path, const JournalHeader& header,
                                          std::chrono::milliseconds syncInterval);
    // Continues the journal that ReadJournal returned `contents` for: cuts the damaged tail off
    // (the file is truncated to contents.validBytes) and appends after the last good record.
    static Expected<JournalWriter> Continue(const std::string& path,
                                            const JournalContents& contents,
                                            std::chrono::milliseconds syncInterval);

    JournalWriter(JournalWriter&& other) noexcept;
    JournalWriter& operator=(JournalWriter&& other) noexcept;
    JournalWriter(const JournalWriter&) = delete;
    JournalWriter& operator=(const JournalWriter&) = delete;
    ~JournalWriter();

    // Appends one record (at most kMaxJournalRecordBytes) in a single write; syncs when the
    // last sync is older than the interval. Errors name the file and the system's reason.
    Status Append(std::string_view payload);
    // Forces what was appended to disk (for a clean stop).
    Status Sync();

    const std::string& path() const { return path_; }

private:
    JournalWriter(std::string path, int fd, std::chrono::milliseconds syncInterval);

    std::string path_;
    int fd_ = -1;
    std::chrono::milliseconds syncInterval_;
    std::chrono::steady_clock::time_point lastSync_;
    std::string buffer_;  // one record's bytes, kept to avoid an allocation per append
};

}  // namespace rayfarm::coordinator
