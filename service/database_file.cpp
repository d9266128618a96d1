#include "service/database_file.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace rayfarm::service {
namespace {

// The file header's layout: https://www.sqlite.org/fileformat2.html#the_database_header
constexpr size_t kHeaderBytes = 100;
constexpr char kMagic[] = "SQLite format 3";  // and its terminating zero: 16 bytes

uint32_t BigEndian(const unsigned char* bytes, int count) {
    uint32_t value = 0;
    for (int i = 0; i < count; ++i) value = (value << 8) | bytes[i];
    return value;
}

}  // namespace

Status CheckDatabaseFile(const std::string& path) {
    std::error_code error;
    const uintmax_t size = std::filesystem::file_size(path, error);
    if (error) return Status::Error(path + ": cannot read the database: " + error.message());
    if (size == 0) return Status::Ok();
    std::array<unsigned char, kHeaderBytes> header{};
    std::ifstream in(path, std::ios::binary);
    in.read(reinterpret_cast<char*>(header.data()), std::streamsize(header.size()));
    const size_t read = size_t(in.gcount());
    if (read < sizeof kMagic || std::memcmp(header.data(), kMagic, sizeof kMagic) != 0) {
        return Status::Error(path +
                             ": not an SQLite database (its first bytes are not SQLite's "
                             "header); refusing to open it. Move it away to start with an "
                             "empty state, or restore it from a backup");
    }
    if (read < kHeaderBytes) {
        return Status::Error(path + ": truncated: " + std::to_string(size) +
                             " bytes, shorter than the database header; refusing to open it");
    }
    // Page size 1 means 65536; the page count counts only when the "version-valid-for"
    // number matches the change counter (older writers did not keep it).
    const uint32_t pageSizeField = BigEndian(&header[16], 2);
    const uint64_t pageSize = pageSizeField == 1 ? 65536 : pageSizeField;
    const uint32_t changeCounter = BigEndian(&header[24], 4);
    const uint32_t pageCount = BigEndian(&header[28], 4);
    const uint32_t validFor = BigEndian(&header[92], 4);
    const uintmax_t walSize = std::filesystem::file_size(path + "-wal", error);
    const bool walHoldsPages = !error && walSize > 0;
    if (pageCount != 0 && changeCounter == validFor && !walHoldsPages &&
        uint64_t(size) < pageCount * pageSize) {
        return Status::Error(path + ": truncated: its header says " +
                             std::to_string(pageCount * pageSize) + " bytes (" +
                             std::to_string(pageCount) + " pages), the file has " +
                             std::to_string(size) + "; refusing to open it");
    }
    return Status::Ok();
}

}  // namespace rayfarm::service
