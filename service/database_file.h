#pragma once

#include <string>

#include "common/util/status.h"

namespace rayfarm::service {

// Checks an existing database file before SQLite opens it for writing, from its bytes alone:
// the 100-byte header must start with SQLite's magic string, and the file must be as long as
// the header says (when the header's page count is valid and no write-ahead log beside the
// file holds pages of its own). A 0-byte file passes: SQLite's empty database, left by a crash
// between creating the file and the first transaction. Errors name the file and what is wrong.
// The checks SQLite does itself (PRAGMA quick_check) come after, on an open connection.
Status CheckDatabaseFile(const std::string& path);

}  // namespace rayfarm::service
