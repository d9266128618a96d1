#include "coordinator/journal.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <utility>

namespace rayfarm::coordinator {
namespace {

constexpr std::string_view kMagic = "RAYFARMJ";
constexpr size_t kPreambleBytes = kMagic.size() + 4;
constexpr size_t kRecordHeadBytes = 8;  // length, checksum

void PutU32(std::string& out, uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(char((v >> (8 * i)) & 0xffu));
}

uint32_t GetU32(const char* p) {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= uint32_t(uint8_t(p[i])) << (8 * i);
    return v;
}

// The checksum covers the length too, so a damaged length is caught even when the bytes it
// then points at happen to be readable.
uint32_t RecordChecksum(const char* lengthBytes, std::string_view payload) {
    uLong crc = crc32(0L, Z_NULL, 0);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(lengthBytes), 4);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(payload.data()), uInt(payload.size()));
    return uint32_t(crc);
}

void AppendRecord(std::string& out, std::string_view payload) {
    const size_t start = out.size();
    PutU32(out, uint32_t(payload.size()));
    PutU32(out, RecordChecksum(out.data() + start, payload));
    out.append(payload);
}

// The header record's payload: the two strings, each length-prefixed.
std::string EncodeHeader(const JournalHeader& header) {
    std::string out;
    PutU32(out, uint32_t(header.sceneHash.size()));
    out += header.sceneHash;
    PutU32(out, uint32_t(header.settings.size()));
    out += header.settings;
    return out;
}

bool DecodeHeader(std::string_view bytes, JournalHeader& header) {
    size_t at = 0;
    auto field = [&](std::string& into) {
        if (bytes.size() - at < 4) return false;
        const uint32_t n = GetU32(bytes.data() + at);
        at += 4;
        if (bytes.size() - at < n) return false;
        into.assign(bytes.data() + at, n);
        at += n;
        return true;
    };
    return field(header.sceneHash) && field(header.settings) && at == bytes.size();
}

// Reads the record at the stream's position into `payload`. False when fewer bytes remain
// than it claims, it claims more than a record may hold, or its checksum is wrong; the length
// is checked against what the file still holds before anything is allocated.
bool NextRecord(std::istream& in, uint64_t& remaining, std::string& payload) {
    if (remaining < kRecordHeadBytes) return false;
    std::array<char, kRecordHeadBytes> head;
    if (!in.read(head.data(), head.size())) return false;
    const uint32_t length = GetU32(head.data());
    const uint32_t checksum = GetU32(head.data() + 4);
    if (length > kMaxJournalRecordBytes || remaining - kRecordHeadBytes < length) return false;
    payload.resize(length);
    if (!in.read(payload.data(), length)) return false;
    if (RecordChecksum(head.data(), payload) != checksum) return false;
    remaining -= kRecordHeadBytes + length;
    return true;
}

Status SystemError(const std::string& what, const std::string& path) {
    return Status::Error(what + " " + path + ": " + std::strerror(errno));
}

// write(2) until every byte is out (a regular file may still return short counts).
Status WriteAll(int fd, std::string_view bytes, const std::string& path) {
    while (!bytes.empty()) {
        const ssize_t n = ::write(fd, bytes.data(), bytes.size());
        if (n < 0) {
            if (errno == EINTR) continue;
            return SystemError("cannot write journal", path);
        }
        bytes.remove_prefix(size_t(n));
    }
    return Status::Ok();
}

}  // namespace

Expected<JournalContents> ReadJournal(const std::string& path) {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) return SystemError("cannot read journal", path);
    const auto size = uint64_t(in.tellg());
    in.seekg(0);
    std::array<char, kPreambleBytes> preamble;
    if (size < kPreambleBytes || !in.read(preamble.data(), preamble.size()) ||
        std::string_view(preamble.data(), kMagic.size()) != kMagic) {
        return Status::Error(path + ": not a rayfarm journal");
    }
    const uint32_t version = GetU32(preamble.data() + kMagic.size());
    if (version != kJournalVersion) {
        return Status::Error(path + ": journal version " + std::to_string(version) +
                             ", this build reads version " + std::to_string(kJournalVersion));
    }
    JournalContents contents;
    uint64_t remaining = size - kPreambleBytes;
    std::string payload;
    if (!NextRecord(in, remaining, payload) || !DecodeHeader(payload, contents.header)) {
        return Status::Error(path + ": the journal's header record is damaged");
    }
    while (NextRecord(in, remaining, payload)) contents.records.push_back(payload);
    contents.validBytes = size - remaining;
    contents.droppedBytes = remaining;
    return contents;
}

JournalWriter::JournalWriter(std::string path, int fd, std::chrono::milliseconds syncInterval)
    : path_(std::move(path)),
      fd_(fd),
      syncInterval_(syncInterval),
      lastSync_(std::chrono::steady_clock::now()) {}

JournalWriter::JournalWriter(JournalWriter&& other) noexcept
    : path_(std::move(other.path_)),
      fd_(std::exchange(other.fd_, -1)),
      syncInterval_(other.syncInterval_),
      lastSync_(other.lastSync_),
      buffer_(std::move(other.buffer_)) {}

JournalWriter& JournalWriter::operator=(JournalWriter&& other) noexcept {
    if (this != &other) {
        if (fd_ >= 0) ::close(fd_);
        path_ = std::move(other.path_);
        fd_ = std::exchange(other.fd_, -1);
        syncInterval_ = other.syncInterval_;
        lastSync_ = other.lastSync_;
        buffer_ = std::move(other.buffer_);
    }
    return *this;
}

JournalWriter::~JournalWriter() {
    if (fd_ >= 0) ::close(fd_);
}

Expected<JournalWriter> JournalWriter::Create(const std::string& path, const JournalHeader& header,
                                              std::chrono::milliseconds syncInterval) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) return SystemError("cannot create journal", path);
    JournalWriter writer(path, fd, syncInterval);
    std::string bytes(kMagic);
    PutU32(bytes, kJournalVersion);
    AppendRecord(bytes, EncodeHeader(header));
    RAYFARM_RETURN_IF_ERROR(WriteAll(fd, bytes, path));
    RAYFARM_RETURN_IF_ERROR(writer.Sync());
    return writer;
}

Expected<JournalWriter> JournalWriter::Continue(const std::string& path,
                                                const JournalContents& contents,
                                                std::chrono::milliseconds syncInterval) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) return SystemError("cannot open journal", path);
    JournalWriter writer(path, fd, syncInterval);
    if (::ftruncate(fd, off_t(contents.validBytes)) != 0 ||
        ::lseek(fd, off_t(contents.validBytes), SEEK_SET) < 0) {
        return SystemError("cannot cut the damaged tail of journal", path);
    }
    RAYFARM_RETURN_IF_ERROR(writer.Sync());
    return writer;
}

Status JournalWriter::Append(std::string_view payload) {
    if (payload.size() > kMaxJournalRecordBytes) {
        return Status::Error("journal " + path_ + ": a record of " +
                             std::to_string(payload.size()) + " bytes is over the limit");
    }
    buffer_.clear();
    AppendRecord(buffer_, payload);
    RAYFARM_RETURN_IF_ERROR(WriteAll(fd_, buffer_, path_));
    if (std::chrono::steady_clock::now() - lastSync_ >= syncInterval_) return Sync();
    return Status::Ok();
}

Status JournalWriter::Sync() {
    if (::fdatasync(fd_) != 0) return SystemError("cannot sync journal", path_);
    lastSync_ = std::chrono::steady_clock::now();
    return Status::Ok();
}

}  // namespace rayfarm::coordinator
